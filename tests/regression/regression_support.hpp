#pragma once
/// \file
/// Helpers for the end-to-end tests: they run the real `rubble` program (its path comes from
/// the build as RUBBLE_EXE) in a temporary folder and read back what it wrote.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace rubble::regression {

namespace fs = std::filesystem;

inline const std::string kExe = RUBBLE_EXE;
inline const std::string kSource = RUBBLE_SOURCE_DIR;

/// A fresh directory under the system temp dir, removed at the end of the test (kept when
/// the test failed, for a look).
class TempDir {
public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("rubble_reg_") + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" +
                       info->name();
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / name;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    if (!::testing::Test::HasFailure()) fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  [[nodiscard]] const fs::path& path() const { return path_; }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return file(name);
  }

private:
  fs::path path_;
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

struct Result {
  int code = -1;      ///< exit status; 128 + signal number if killed by a signal
  std::string output; ///< stdout and stderr together
};

/// Starts `rubble args...` with stdout and stderr going to `log`; returns the child's pid.
inline pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv_s{kExe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(kExe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

inline int wait_code(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

/// Runs `rubble args...` to the end.
inline Result run(const TempDir& dir, const std::vector<std::string>& args) {
  static int n = 0;
  const std::string log = dir.file("rubble_" + std::to_string(n++) + ".log");
  Result r;
  r.code = wait_code(spawn(args, log));
  r.output = read_bytes(log);
  return r;
}

inline std::string describe(const std::vector<std::string>& args, const Result& r) {
  std::string s = "rubble";
  for (const auto& a : args) s += " '" + a + "'";
  return s + "\nexit " + std::to_string(r.code) + ", output:\n" + r.output;
}

/// A CSV table with a header.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  [[nodiscard]] std::size_t col(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    throw std::runtime_error("no column " + name);
  }
  [[nodiscard]] double num(std::size_t row, const std::string& name) const {
    return std::stod(rows.at(row).at(col(name)));
  }
  [[nodiscard]] const std::string& str(std::size_t row, const std::string& name) const {
    return rows.at(row).at(col(name));
  }
};

inline Csv read_csv(const std::string& path) {
  Csv t;
  std::istringstream in(read_bytes(path));
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string c;
    std::istringstream ss(l);
    while (std::getline(ss, c, ',')) f.push_back(c);
    if (!l.empty() && l.back() == ',') f.emplace_back();
    return f;
  };
  if (std::getline(in, line)) t.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(split(line));
  return t;
}

inline nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_bytes(path)); }

/// A gtest parameter name from any text: every character but letters and digits becomes '_'.
inline std::string test_name(std::string n) {
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}
/// For INSTANTIATE_TEST_SUITE_P over strings.
inline std::string string_param_name(const ::testing::TestParamInfo<std::string>& i) { return test_name(i.param); }

/// The parts of a rubble .vtu file (appended raw data, UInt64 block headers) that the tests
/// need: the points and the Float64 point arrays by name. Written from the VTK file format
/// description, independently of rubble's writer.
struct Vtu {
  std::size_t points = 0;
  std::vector<double> xyz;                          ///< 3 per point
  std::map<std::string, std::vector<double>> f64;   ///< Float64 arrays
  std::map<std::string, int> components;            ///< of every array
};

inline Vtu read_vtu(const std::string& path) {
  const std::string b = read_bytes(path);
  Vtu v;
  auto attr = [](const std::string& tag, const std::string& key) -> std::string {
    const auto p = tag.find(" " + key + "=\"");
    if (p == std::string::npos) return "";
    const auto s = p + key.size() + 3;
    return tag.substr(s, tag.find('"', s) - s);
  };
  const auto piece = b.find("<Piece ");
  if (piece == std::string::npos) throw std::runtime_error(path + ": no Piece");
  v.points = std::stoull(attr(b.substr(piece, b.find('>', piece) - piece), "NumberOfPoints"));
  const auto app = b.find("<AppendedData");
  if (app == std::string::npos) throw std::runtime_error(path + ": no AppendedData");
  const auto base = b.find('_', app) + 1;
  const auto points_tag = b.find("<Points>");
  for (auto p = b.find("<DataArray "); p != std::string::npos && p < app; p = b.find("<DataArray ", p + 1)) {
    const std::string tag = b.substr(p, b.find('>', p) - p);
    const std::string name = attr(tag, "Name"), type = attr(tag, "type");
    const std::string nc = attr(tag, "NumberOfComponents");
    v.components[name] = nc.empty() ? 1 : std::stoi(nc);
    if (type != "Float64") continue;
    const std::size_t off = base + std::stoull(attr(tag, "offset"));
    std::uint64_t nbytes = 0;
    std::memcpy(&nbytes, b.data() + off, 8);
    std::vector<double> d(nbytes / 8);
    std::memcpy(d.data(), b.data() + off + 8, nbytes);
    if (p > points_tag && name == "Points") v.xyz = std::move(d);
    else v.f64[name] = std::move(d);
  }
  return v;
}

/// The highest-numbered particles_NNNNNN.vtu of a run folder ("" if none).
inline std::string last_frame(const std::string& dir) {
  std::string best;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("particles_", 0) == 0 && n.size() > 4 && n.substr(n.size() - 4) == ".vtu" && n > best) best = n;
  }
  return best.empty() ? "" : (fs::path(dir) / best).string();
}

/// Rayleigh time from its definition (Li et al. 2005), independent of the library:
/// T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
inline double rayleigh(double radius, double E, double nu, double rho) {
  const double G = E / (2 * (1 + nu));
  return 3.14159265358979323846 * radius * std::sqrt(rho / G) / (0.1631 * nu + 0.8766);
}

/// Sphere mass from the diameter.
inline double sphere_mass(double rho, double d) { return rho * 3.14159265358979323846 / 6.0 * d * d * d; }

/// Checks the mass balance of a finished run folder from its own files:
///  * every row of timeseries.csv: initial + fed = system + sinks + left the domain to 1e-9
///    of the mass put in. The CSV prints 10 significant digits, so each value x carries an
///    error <= 0.5e-9 |x|; with non-negative terms the two sides of the balance can differ by
///    at most 0.5e-9 (in) + 0.5e-9 (sum of the outs) = 1e-9 (in) from printing alone, plus the
///    ~1e-16 round-off of the sums: the tolerance is 1e-9 (in) (1 + 1e-6). (The CSV cannot
///    show more; summary.json, with 17 digits, is checked below 1e-9 with room to spare.)
///  * summary.json: mass_balance_kg.error below 1e-9 of the mass put in (the terms are sums of
///    the same particle masses in other orders: round-off only, ~1e-15 measured).
///  * product.csv: the masses sum to through_sinks + left_domain (10 digits per mass: the sum
///    is off by at most 0.5e-9 of the total), and per sink to the summary's figure.
///  * a completed run's last timeseries row holds the summary's fed mass (to 10 digits).
inline void expect_mass_balance(const std::string& out) {
  const nlohmann::json s = read_json(out + "/summary.json");
  const auto& mb = s.at("mass_balance_kg");
  const double initial = mb.at("initial").get<double>(), fed = mb.at("fed").get<double>();
  const double in = initial + fed;
  ASSERT_GT(in, 0.0) << out;
  EXPECT_LT(std::fabs(mb.at("error").get<double>()), 1e-9 * in) << out;
  const double out_sum = mb.at("in_system").get<double>() + mb.at("through_sinks").get<double>() +
                         mb.at("left_domain").get<double>();
  EXPECT_LT(std::fabs(in - out_sum), 1e-9 * in) << out;

  const Csv ts = read_csv(out + "/timeseries.csv");
  ASSERT_FALSE(ts.rows.empty()) << out;
  double last_fed = 0, last_sinks = 0, last_lost = 0;
  for (std::size_t r = 0; r < ts.rows.size(); ++r) {
    const double f = ts.num(r, "mass_fed_kg"), sys = ts.num(r, "mass_system_kg");
    const double snk = ts.num(r, "mass_sinks_kg"), lost = ts.num(r, "mass_lost_kg");
    EXPECT_LE(std::fabs(initial + f - (sys + snk + lost)), 1e-9 * (1 + 1e-6) * std::max(in, 1e-12))
        << out << " timeseries row " << r << " (t = " << ts.str(r, "time_s") << ")";
    // cumulative figures never decrease
    EXPECT_GE(f, last_fed) << "row " << r;
    EXPECT_GE(snk, last_sinks) << "row " << r;
    EXPECT_GE(lost, last_lost) << "row " << r;
    last_fed = f;
    last_sinks = snk;
    last_lost = lost;
  }
  if (s.at("completed").get<bool>()) {
    // a stopped run's summary is at the stop, its last row at the output before it
    EXPECT_NEAR(last_fed, fed, 5e-10 * fed + 1e-300) << "last timeseries row against summary.json";
  }

  const Csv pr = read_csv(out + "/product.csv");
  double total = 0;
  std::map<std::string, double> by_sink;
  for (std::size_t r = 0; r < pr.rows.size(); ++r) {
    total += pr.num(r, "mass_kg");
    by_sink[pr.str(r, "sink")] += pr.num(r, "mass_kg");
  }
  const double left = mb.at("through_sinks").get<double>() + mb.at("left_domain").get<double>();
  EXPECT_LE(std::fabs(total - left), 1e-9 * std::max(left, 1e-12)) << out << ": product.csv sum " << total;
  for (const auto& [name, m] : mb.at("sinks").items()) {
    const double want = m.get<double>();
    EXPECT_LE(std::fabs(by_sink[name] - want), 1e-9 * std::max(want, 1e-12)) << "sink " << name;
  }
  const double dom = mb.at("left_domain").get<double>();
  EXPECT_LE(std::fabs(by_sink["domain"] - dom), 1e-9 * std::max(dom, 1e-12)) << "left the domain";
}

} // namespace rubble::regression
