#include "rubble/io/vtk_writer.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <unordered_set>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/particles/particle_store.hpp"

namespace rubble {

namespace {

static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian machines are not supported");
// Points are written straight from the Vec3 arrays: three packed doubles each.
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>);

constexpr std::string_view byte_order() {
  return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

constexpr std::uint8_t vtk_vertex = 1;
constexpr std::uint8_t vtk_triangle = 5;

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    case '\'': out += "&apos;"; break;
    default: out += c;
    }
  }
  return out;
}

template <class T> constexpr std::string_view vtk_type() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  else if constexpr (std::is_same_v<T, std::uint64_t>) return "UInt64";
  else if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
  else static_assert(sizeof(T) == 0, "no VTK type for T");
}

/// Checks an attribute section (PointData or CellData): sizes, names, duplicates.
void check_arrays(const std::string& path, const std::vector<VtkArray>& arrays, std::size_t tuples,
                  std::string_view section) {
  std::unordered_set<std::string> seen;
  for (const auto& a : arrays) {
    if (a.name.empty()) throw InputError(fmt::format("{}: {} array with an empty name", path, section));
    if (!seen.insert(a.name).second)
      throw InputError(fmt::format("{}: {} array '{}' given twice", path, section, a.name));
    if (a.components < 1)
      throw InputError(fmt::format("{}: {} array '{}': {} components, must be >= 1", path, section, a.name,
                                   a.components));
    const std::size_t want = tuples * static_cast<std::size_t>(a.components);
    if (a.size() != want)
      throw InputError(fmt::format("{}: {} array '{}' has {} values, expected {} ({} tuples of {})", path,
                                   section, a.name, a.size(), want, tuples, a.components));
  }
}

/// The XML of one .vtu and the appended blocks it refers to, written in the same order.
class VtuDoc {
public:
  using Writer = std::function<void(AtomicFile&)>;

  void line(std::string_view s, int indent) {
    xml_.append(static_cast<std::size_t>(2 * indent), ' ');
    xml_ += s;
    xml_ += '\n';
  }

  /// A DataArray element of `nbytes` bytes appended by `w`.
  void data_array(std::string_view type, std::string_view name, int components, std::uint64_t nbytes, Writer w,
                  int indent) {
    line(fmt::format(R"(<DataArray type="{}" Name="{}" NumberOfComponents="{}" format="appended" offset="{}"/>)",
                     type, xml_escape(name), components, offset_),
         indent);
    offset_ += sizeof(std::uint64_t) + nbytes;
    blocks_.push_back({nbytes, std::move(w)});
  }

  void array(const VtkArray& a, int indent) {
    std::visit(
        [&](const auto& v) {
          using T = typename std::decay_t<decltype(v)>::value_type;
          const std::uint64_t nbytes = v.size() * sizeof(T);
          data_array(vtk_type<T>(), a.name, a.components, nbytes,
                     [&v, nbytes](AtomicFile& f) { f.write(v.data(), nbytes); }, indent);
        },
        a.data);
  }

  /// An array of `n` values of T produced by gen(k), written in chunks.
  template <class T, class Gen>
  void generated(std::string_view name, std::size_t n, Gen gen, int indent) {
    data_array(vtk_type<T>(), name, 1, n * sizeof(T),
               [n, gen](AtomicFile& f) {
                 constexpr std::size_t chunk = 8192;
                 std::vector<T> buf(std::min(n, chunk));
                 for (std::size_t k0 = 0; k0 < n; k0 += chunk) {
                   const std::size_t m = std::min(chunk, n - k0);
                   for (std::size_t k = 0; k < m; ++k) buf[k] = gen(k0 + k);
                   f.write(buf.data(), m * sizeof(T));
                 }
               },
               indent);
  }

  void write(AtomicFile& f) const {
    f.write(xml_);
    f.write("  <AppendedData encoding=\"raw\">\n   _");
    for (const auto& b : blocks_) {
      f.write(&b.nbytes, sizeof b.nbytes);
      b.write(f);
    }
    f.write("\n  </AppendedData>\n</VTKFile>\n");
  }

private:
  struct Block {
    std::uint64_t nbytes;
    Writer write;
  };
  std::string xml_;
  std::vector<Block> blocks_;
  std::uint64_t offset_ = 0;
};

void attribute_section(VtuDoc& doc, std::string_view tag, const std::vector<VtkArray>& arrays) {
  std::string open = fmt::format("<{}", tag);
  const auto radius = std::find_if(arrays.begin(), arrays.end(),
                                   [](const VtkArray& a) { return a.name == "radius" && a.components == 1; });
  if (radius != arrays.end()) open += R"( Scalars="radius")";
  open += '>';
  doc.line(open, 3);
  for (const auto& a : arrays) doc.array(a, 4);
  doc.line(fmt::format("</{}>", tag), 3);
}

/// Writes an UnstructuredGrid whose cells all have `nodes` points of VTK type `cell_type`;
/// conn(k) is the k-th connectivity entry.
template <class Conn>
void write_vtu(const std::string& path, std::span<const Vec3> points, std::size_t cells, int nodes,
               std::uint8_t cell_type, Conn conn, const std::vector<VtkArray>& point_data,
               const std::vector<VtkArray>& cell_data) {
  VtuDoc doc;
  doc.line(R"(<?xml version="1.0"?>)", 0);
  doc.line(fmt::format(R"(<VTKFile type="UnstructuredGrid" version="1.0" byte_order="{}" header_type="UInt64">)",
                       byte_order()),
           0);
  doc.line("<UnstructuredGrid>", 1);
  doc.line(fmt::format(R"(<Piece NumberOfPoints="{}" NumberOfCells="{}">)", points.size(), cells), 2);
  attribute_section(doc, "PointData", point_data);
  attribute_section(doc, "CellData", cell_data);
  doc.line("<Points>", 3);
  const std::uint64_t pbytes = points.size() * sizeof(Vec3);
  doc.data_array("Float64", "Points", 3, pbytes, [points, pbytes](AtomicFile& f) { f.write(points.data(), pbytes); },
                 4);
  doc.line("</Points>", 3);
  doc.line("<Cells>", 3);
  const auto nn = static_cast<std::size_t>(nodes);
  doc.generated<std::int64_t>("connectivity", cells * nn, conn, 4);
  // file version 1.0: one offset per cell, the end of its connectivity
  doc.generated<std::int64_t>("offsets", cells, [nn](std::size_t c) { return static_cast<std::int64_t>((c + 1) * nn); },
                              4);
  doc.generated<std::uint8_t>("types", cells, [cell_type](std::size_t) { return cell_type; }, 4);
  doc.line("</Cells>", 3);
  doc.line("</Piece>", 2);
  doc.line("</UnstructuredGrid>", 1);

  AtomicFile f(path);
  doc.write(f);
  f.commit();
}

template <class T> std::vector<T> gather(const T* src, std::span<const Index> live) {
  std::vector<T> out;
  out.reserve(live.size());
  for (Index i : live) out.push_back(src[i]);
  return out;
}

std::vector<double> gather3(const Vec3* src, std::span<const Index> live) {
  std::vector<double> out;
  out.reserve(3 * live.size());
  for (Index i : live) {
    out.push_back(src[i].x);
    out.push_back(src[i].y);
    out.push_back(src[i].z);
  }
  return out;
}

} // namespace

VtkArray VtkArray::vectors(std::string name, std::span<const Vec3> values) {
  std::vector<double> d;
  d.reserve(3 * values.size());
  for (const Vec3& v : values) {
    d.push_back(v.x);
    d.push_back(v.y);
    d.push_back(v.z);
  }
  return VtkArray{std::move(name), 3, Data(std::move(d))};
}

std::size_t VtkArray::size() const {
  return std::visit([](const auto& v) { return v.size(); }, data);
}

void write_vtu_points(const std::string& path, std::span<const Vec3> points, const std::vector<VtkArray>& point_data) {
  check_arrays(path, point_data, points.size(), "PointData");
  write_vtu(path, points, points.size(), 1, vtk_vertex, [](std::size_t k) { return static_cast<std::int64_t>(k); },
            point_data, {});
}

void write_vtu_triangles(const std::string& path, std::span<const Vec3> vertices,
                         std::span<const std::array<std::uint32_t, 3>> triangles,
                         const std::vector<VtkArray>& cell_data, const std::vector<VtkArray>& point_data) {
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (std::uint32_t v : triangles[t])
      if (v >= vertices.size())
        throw InputError(
            fmt::format("{}: triangle {} uses vertex {}, the mesh has {} vertices", path, t, v, vertices.size()));
  check_arrays(path, point_data, vertices.size(), "PointData");
  check_arrays(path, cell_data, triangles.size(), "CellData");
  write_vtu(path, vertices, triangles.size(), 3, vtk_triangle,
            [triangles](std::size_t k) { return static_cast<std::int64_t>(triangles[k / 3][k % 3]); }, point_data,
            cell_data);
}

void write_particles_vtu(const std::string& path, const ParticleStore& ps, const std::vector<VtkArray>& extra) {
  std::vector<Index> live;
  live.reserve(ps.size() - ps.removed_count());
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (!ps.removed(static_cast<Index>(i))) live.push_back(static_cast<Index>(i));

  std::vector<Vec3> points = gather(ps.x(), live);
  std::vector<VtkArray> arrays;
  arrays.reserve(6 + ps.state_names().size() + extra.size());
  arrays.push_back(VtkArray::scalar("radius", gather(ps.radius(), live)));
  arrays.push_back({"velocity", 3, gather3(ps.v(), live)});
  arrays.push_back({"angular_velocity", 3, gather3(ps.w(), live)});
  std::vector<std::int32_t> mat;
  mat.reserve(live.size());
  for (Index i : live) mat.push_back(static_cast<std::int32_t>(ps.material()[i]));
  arrays.push_back(VtkArray::scalar("material", std::move(mat)));
  arrays.push_back(VtkArray::scalar("id", gather<std::uint64_t>(ps.id(), live)));
  arrays.push_back(VtkArray::scalar("mass", gather(ps.mass(), live)));
  for (std::size_t k = 0; k < ps.state_names().size(); ++k)
    arrays.push_back(VtkArray::scalar(ps.state_names()[k], gather(ps.state(k), live)));
  for (std::size_t k = 0; k < ps.id_field_names().size(); ++k) { // ids for display, as doubles
    std::vector<double> ids(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) ids[i] = static_cast<double>(ps.id_state(k)[i]);
    arrays.push_back(VtkArray::scalar(ps.id_field_names()[k], gather(ids.data(), live)));
  }

  for (const VtkArray& a : extra) {
    const auto nc = static_cast<std::size_t>(std::max(a.components, 1));
    if (ps.removed_count() != 0 && a.size() == ps.size() * nc) {
      // one tuple per store index: drop the removed particles' tuples
      VtkArray b{a.name, a.components, {}};
      std::visit(
          [&](const auto& v) {
            std::decay_t<decltype(v)> out;
            out.reserve(live.size() * nc);
            for (Index i : live)
              for (std::size_t c = 0; c < nc; ++c) out.push_back(v[i * nc + c]);
            b.data = std::move(out);
          },
          a.data);
      arrays.push_back(std::move(b));
    } else {
      arrays.push_back(a); // already one tuple per written particle (checked below)
    }
  }
  write_vtu_points(path, points, arrays);
}

PvdSeries::PvdSeries(std::string pvd_path) : path_(std::move(pvd_path)) {}

void PvdSeries::add(double time, const std::string& relative_file, int part) {
  if (!std::isfinite(time)) throw InputError(fmt::format("{}: time step {} is not finite", path_, time));
  if (relative_file.empty()) throw InputError(fmt::format("{}: empty file name at time {}", path_, time));
  if (part < 0) throw InputError(fmt::format("{}: part {} must be >= 0", path_, part));
  const auto same = std::find_if(entries_.begin(), entries_.end(),
                                 [&](const Entry& e) { return e.time == time && e.part == part; });
  if (same != entries_.end()) same->file = relative_file;
  else entries_.push_back({time, part, relative_file});
  write();
}

void PvdSeries::write() const {
  std::string xml = fmt::format("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                                "byte_order=\"{}\">\n  <Collection>\n",
                                byte_order());
  for (const Entry& e : entries_)
    // {} prints the shortest text that reads back as the same double
    xml += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part,
                       xml_escape(e.file));
  xml += "  </Collection>\n</VTKFile>\n";
  AtomicFile f(path_);
  f.write(xml);
  f.commit();
}

} // namespace rubble
