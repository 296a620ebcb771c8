#include "rubble/io/xyz_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <string_view>

#include <fmt/format.h>
#include <zlib.h>

#include "rubble/core/error.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {

namespace {

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == ',' || s[i] == '\r' || s[i] == '\n')) ++i;
    std::size_t j = i;
    while (j < s.size() && !(s[j] == ' ' || s[j] == '\t' || s[j] == ',' || s[j] == '\r' || s[j] == '\n')) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

double to_double(std::string_view t, const std::string& where, const char* what) {
  double v = 0;
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size())
    throw InputError(fmt::format("{}: {} '{}' is not a number", where, what, t));
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: {} = {} is not finite", where, what, t));
  return v;
}

} // namespace

void read_xyz_each(const std::string& path, const std::function<void(const XyzParticle&)>& each,
                   std::optional<std::pair<Vec3, Vec3>>* box) {
  std::unique_ptr<gzFile_s, decltype(&gzclose)> f(gzopen(path.c_str(), "rb"), &gzclose);
  if (!f) throw InputError(fmt::format("{}: cannot open particle file ({})", path, std::strerror(errno)));
  gzbuffer(f.get(), 1 << 17);
  std::vector<ParticleId> ids; // for the uniqueness check
  std::vector<std::size_t> lines; // the line of each id
  std::string line;
  std::vector<char> buf(1 << 12);
  std::size_t lineno = 0;
  while (true) {
    line.clear();
    bool got = false;
    while (gzgets(f.get(), buf.data(), static_cast<int>(buf.size()))) {
      got = true;
      line += buf.data();
      if (!line.empty() && line.back() == '\n') break;
    }
    if (!got) break;
    ++lineno;
    const std::string where = fmt::format("{}:{}", path, lineno);
    if (line.find('\0') != std::string::npos) throw InputError(fmt::format("{}: binary data in a text particle file", where));
    const auto hash = line.find('#');
    if (hash != std::string::npos) {
      const auto b = line.find("box", hash);
      if (b != std::string::npos) {
        auto tok = split(std::string_view(line).substr(b + 3));
        if (tok.size() >= 6) {
          double v[6];
          bool ok = true;
          for (int k = 0; k < 6 && ok; ++k) {
            auto t = tok[k];
            while (!t.empty() && (t.back() == ';')) t.remove_suffix(1);
            auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v[k]);
            ok = ec == std::errc() && p == t.data() + t.size();
          }
          if (ok && box) *box = std::pair{Vec3{v[0], v[2], v[4]}, Vec3{v[1], v[3], v[5]}};
        }
      }
      line.resize(hash);
    }
    auto tok = split(line);
    if (tok.empty()) continue;
    if (tok.size() != 5 && tok.size() != 6 && tok.size() != 9)
      throw InputError(fmt::format("{}: expected 'id x y z radius [material [vx vy vz]]', got {} columns", where, tok.size()));
    XyzParticle p;
    p.line = lineno;
    {
      std::uint64_t id = 0;
      auto [ptr, ec] = std::from_chars(tok[0].data(), tok[0].data() + tok[0].size(), id);
      if (ec != std::errc() || ptr != tok[0].data() + tok[0].size() || id == 0)
        throw InputError(fmt::format("{}: id '{}' must be a positive integer", where, tok[0]));
      p.id = id;
    }
    p.position = {to_double(tok[1], where, "x"), to_double(tok[2], where, "y"), to_double(tok[3], where, "z")};
    p.radius = to_double(tok[4], where, "radius");
    if (!(p.radius > 0)) throw InputError(fmt::format("{}: radius = {} m, must be > 0", where, tok[4]));
    if (tok.size() >= 6) p.material = std::string(tok[5]);
    if (tok.size() == 9)
      p.velocity = {to_double(tok[6], where, "vx"), to_double(tok[7], where, "vy"), to_double(tok[8], where, "vz")};
    ids.push_back(p.id);
    lines.push_back(lineno);
    each(p);
  }
  int err = 0;
  const char* msg = gzerror(f.get(), &err);
  if (err != Z_OK && err != Z_STREAM_END)
    throw InputError(fmt::format("{}: read error after line {} ({})", path, lineno, msg));
  // ids must be unique: name the line of the second occurrence
  std::vector<std::size_t> order(ids.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (ids[order[k]] == ids[order[k - 1]])
      throw InputError(fmt::format("{}:{}: particle id {} appears twice (first on line {})", path, lines[order[k]],
                                   ids[order[k]], lines[order[k - 1]]));
}

XyzFile read_xyz(const std::string& path) {
  XyzFile out;
  read_xyz_each(path, [&](const XyzParticle& p) { out.particles.push_back(p); }, &out.box);
  return out;
}

namespace {
void add_one(Simulation& sim, const XyzParticle& p, const std::string& path, const std::string& default_material) {
  const MaterialTable& mats = sim.materials();
  {
    const std::string& name = p.material.empty() ? default_material : p.material;
    const auto m = mats.find(name);
    if (!m) throw InputError(fmt::format("{}:{}: particle {} has unknown material '{}'", path, p.line, p.id, name));
    ParticleInit pi;
    pi.id = p.id;
    pi.position = p.position;
    pi.velocity = p.velocity;
    pi.radius = p.radius;
    pi.material = *m;
    sim.add_particle(pi);
  }
}
} // namespace

std::size_t load_xyz(Simulation& sim, const XyzFile& file, const std::string& path,
                     const std::string& default_material) {
  sim.particles().reserve(sim.particles().size() + file.particles.size());
  for (const auto& p : file.particles) add_one(sim, p, path, default_material);
  return file.particles.size();
}

std::size_t load_xyz(Simulation& sim, const std::string& path, const std::string& default_material,
                     std::optional<std::pair<Vec3, Vec3>>* box) {
  std::size_t n = 0;
  read_xyz_each(path, [&](const XyzParticle& p) {
    add_one(sim, p, path, default_material);
    ++n;
  }, box);
  return n;
}

} // namespace rubble
