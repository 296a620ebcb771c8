#pragma once
/// \file
/// Named index types. A ParticleId never changes and is never reused; a particle's index in
/// the store changes whenever the store is sorted or compacted.
#include <cstdint>

namespace rubble {

using ParticleId = std::uint64_t; ///< permanent, unique identity of a particle
using MaterialId = std::uint32_t; ///< index into the material table
using Index = std::uint32_t;      ///< current position in the particle store
using WallElementId = std::uint64_t; ///< permanent identity of a wall element (plane, triangle)
// What an unsigned 32-bit number counts, by name (aliases: the compiler does not yet tell
// them apart; a strong type for each is the next step):
using ListOffset = std::uint32_t;  ///< a position in a CSR list: a listed pair, a wall pair, a cross slot
using WallSlot = std::uint32_t;    ///< current position of a wall element in the simulation's walls
using VertexIndex = std::uint32_t; ///< a welded vertex of a mesh
using PartIndex = std::uint32_t;   ///< a machine part (0: the fixed world)
using SurfaceGroup = std::uint32_t; ///< the surface (plate, mesh) a triangle belongs to

} // namespace rubble
