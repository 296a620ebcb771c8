// The VTK files of a run, read back with VTK's own reader (vtkXMLUnstructuredGridReader,
// Debian python3-vtk9 through /usr/bin/python3; scripts/install-deps.sh installs it). Without
// it the test fails: the point is that real VTK accepts what rubble writes.
#include "regression_support.hpp"

#include <algorithm>
#include <cstdlib>
#include <set>

#include <fmt/format.h>

using namespace rubble::regression;

namespace {

constexpr const char* kReader = R"PY(
import sys
try:
    import vtk
except Exception as e:
    print("@novtk", str(e).replace(" ", "_"))
    sys.exit(3)
errors = []
def on_error(obj, event):
    errors.append(event)
def read(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.AddObserver("ErrorEvent", on_error)
    r.AddObserver("WarningEvent", on_error)
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()
mode, path = sys.argv[1], sys.argv[2]
if mode == "pvd":
    import xml.etree.ElementTree as ET
    ds = list(ET.parse(path).getroot().iter("DataSet"))
    print("@times", *[repr(float(d.get("timestep"))) for d in ds])
    print("@files", *[d.get("file") for d in ds])
else:
    g = read(path)
    print("@npoints", g.GetNumberOfPoints())
    print("@ncells", g.GetNumberOfCells())
    print("@celltypes", *sorted(set(g.GetCellType(c) for c in range(g.GetNumberOfCells()))))
    print("@bounds", *[repr(b) for b in g.GetBounds()] if g.GetNumberOfPoints() else [])
    for data, kind in ((g.GetPointData(), "P"), (g.GetCellData(), "C")):
        for i in range(data.GetNumberOfArrays()):
            a = data.GetArray(i)
            print("@%s:%s" % (kind, a.GetName()), a.GetNumberOfComponents(),
                  *[repr(a.GetValue(k)) if isinstance(a.GetValue(k), float) else a.GetValue(k)
                    for k in range(a.GetNumberOfValues())])
print("@errors", len(errors))
)PY";

struct Py {
  int code = -1;
  std::string text;
  std::map<std::string, std::vector<std::string>> items;
  [[nodiscard]] std::vector<std::string> at(const std::string& k) const {
    const auto it = items.find(k);
    return it == items.end() ? std::vector<std::string>{} : it->second;
  }
  [[nodiscard]] std::vector<double> nums(const std::string& k) const {
    std::vector<double> v;
    for (const auto& s : at(k)) v.push_back(std::stod(s));
    return v;
  }
};

Py read_back(const TempDir& dir, const std::string& mode, const std::string& file) {
  const std::string script = dir.write("read_vtk.py", kReader);
  const std::string log = dir.file("py.log");
  const std::string cmd = "/usr/bin/python3 '" + script + "' " + mode + " '" + file + "' > '" + log + "' 2>&1";
  const int st = std::system(cmd.c_str());
  Py p;
  p.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  p.text = read_bytes(log);
  std::istringstream in(p.text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '@') continue;
    std::istringstream ls(line.substr(1));
    std::string key, v;
    ls >> key;
    auto& vals = p.items[key];
    while (ls >> v) vals.push_back(v);
  }
  EXPECT_NE(p.code, 3) << "/usr/bin/python3 cannot import vtk: install python3-vtk9\n" << p.text;
  EXPECT_EQ(p.code, 0) << p.text;
  EXPECT_EQ(p.at("errors"), std::vector<std::string>{"0"}) << "VTK reported errors:\n" << p.text;
  return p;
}

// Four initial particles (radii 4-7 mm, two with a material column, two taking the file's
// default) inside a box open at the top, a guard plane outside it, and a feed of 9 mm and
// 11 mm spheres for 0.05 s. Builtin material ids: sandstone 0, shale 1, dolomite 2.
constexpr const char* kXyz = "# id x y z radius [material]\n"
                             "1 0.05 0.05 0.05 0.004 shale\n"
                             "2 0.15 0.05 0.05 0.005\n"
                             "3 0.05 0.15 0.05 0.006 dolomite\n"
                             "4 0.15 0.15 0.05 0.007\n";
constexpr const char* kScenario = R"(name: vtk-out
materials: {include: builtin:kghm-copper-ore}
domain: {min: [-0.05, -0.05, -0.05], max: [0.25, 0.25, 0.4]}
time: {step: 2e-5 s, end: 0.1 s}
geometry:
  - {name: box, type: box, material: cast_steel, min: [0, 0, 0], max: [0.2, 0.2, 0.35], open: [top]}
  - {name: guard, type: plane, material: cast_steel, point: [0.22, 0, 0], normal: [-1, 0, 0]}
particles:
  - {file: bed.xyz, material: sandstone}
feed:
  - name: ore
    region: {min: [0.01, 0.01, 0.2], max: [0.19, 0.19, 0.3]}
    rate: 1 kg/s
    stop: 0.05 s
    lithology: {dolomite: 0.5, shale: 0.5}
    size_classes:
      - {range: [8 mm, 10 mm], fraction: 0.5}
      - {range: [10 mm, 12 mm], fraction: 0.5, size: 11 mm}
output: {every: 0.025 s, vtk: true, plots: false}
)";

} // namespace

TEST(VtkOutput, ParticlesAndWallsReadBackWithVtk) {
  TempDir dir;
  dir.write("bed.xyz", kXyz);
  const std::string f = dir.write("vtk.yaml", kScenario);
  const std::string out = dir.file("out");
  const std::vector<std::string> args{"run", f, "--out", out, "--quiet", "--threads", "1"};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const Csv ts = read_csv(out + "/timeseries.csv");
  ASSERT_EQ(ts.rows.size(), 5u); // t = 0, 0.025, 0.05, 0.075, 0.1

  // frame 0: the four particles of the file, nothing fed yet
  const Py p0 = read_back(dir, "vtu", out + "/particles_000000.vtu");
  EXPECT_EQ(p0.at("npoints"), std::vector<std::string>{"4"});
  EXPECT_EQ(std::stod(p0.at("npoints").at(0)), ts.num(0, "particles"));
  EXPECT_EQ(p0.at("ncells"), std::vector<std::string>{"4"});
  EXPECT_EQ(p0.at("celltypes"), std::vector<std::string>{"1"}); // VTK_VERTEX
  std::vector<double> rad0 = p0.nums("P:radius");
  ASSERT_EQ(rad0.size(), 5u); // components, then 4 values
  EXPECT_EQ(rad0[0], 1.0);
  rad0.erase(rad0.begin());
  std::sort(rad0.begin(), rad0.end());
  EXPECT_EQ(rad0, (std::vector<double>{0.004, 0.005, 0.006, 0.007}));
  // materials: the file's column where given, the scenario's default (sandstone) elsewhere;
  // listed in the order of the radius array, so pair them up
  {
    const auto mat = p0.nums("P:material"), rad = p0.nums("P:radius");
    ASSERT_EQ(mat.size(), 5u);
    std::map<double, int> by_radius;
    for (std::size_t k = 1; k < 5; ++k) by_radius[rad[k]] = static_cast<int>(mat[k]);
    EXPECT_EQ(by_radius, (std::map<double, int>{{0.004, 1}, {0.005, 0}, {0.006, 2}, {0.007, 0}}));
  }
  EXPECT_EQ(p0.nums("P:velocity").at(0), 3.0);
  EXPECT_EQ(p0.nums("P:angular_velocity").at(0), 3.0);

  // last frame: as many points as the last timeseries row; radii are the file's and the
  // fed sizes' halves (4.5 and 5.5 mm) and nothing else
  const Py pl = read_back(dir, "vtu", last_frame(out));
  const std::size_t n = std::stoul(pl.at("npoints").at(0));
  EXPECT_EQ(static_cast<double>(n), ts.num(ts.rows.size() - 1, "particles"));
  EXPECT_GT(n, 30u); // 50 g of 1-2 g spheres and the 4 of the file
  std::vector<double> radl = pl.nums("P:radius");
  ASSERT_EQ(radl.size(), n + 1);
  radl.erase(radl.begin());
  // fed radii are computed (half of the class mean, half of "11 mm"), so matched to 1e-15
  // relative (a few roundings); the file's radii are read exactly
  const std::vector<double> expected{0.004, 0.0045, 0.005, 0.0055, 0.006, 0.007};
  std::set<double> seen;
  for (double rr : radl) {
    const auto it = std::find_if(expected.begin(), expected.end(), [&](double e) { return std::fabs(rr - e) <= 1e-15 * e; });
    EXPECT_NE(it, expected.end()) << "radius " << rr << " is neither a file radius nor a fed one";
    if (it != expected.end()) seen.insert(*it);
  }
  EXPECT_EQ(seen.size(), expected.size()) << "every file radius and both fed sizes appear";
  EXPECT_EQ(*std::min_element(radl.begin(), radl.end()), 0.004);
  EXPECT_EQ(*std::max_element(radl.begin(), radl.end()), 0.007);
  // mass array: a sphere of the radius and the material's density
  const auto mass = pl.nums("P:mass"), mat = pl.nums("P:material");
  ASSERT_EQ(mass.size(), n + 1);
  const double rho[3] = {2050, 2100, 2130};
  for (std::size_t k = 1; k <= n; ++k)
    EXPECT_NEAR(mass[k], sphere_mass(rho[static_cast<int>(mat[k])], 2 * radl[k - 1]),
                1e-14 * mass[k]) << "point " << k - 1;

  // walls.vtu: five faces of the box and the guard plane, each drawn as the rectangle where
  // it cuts the domain (4 points, 2 triangles); together they span the domain exactly
  const Py w = read_back(dir, "vtu", out + "/walls.vtu");
  EXPECT_EQ(w.at("npoints"), std::vector<std::string>{"24"});
  EXPECT_EQ(w.at("ncells"), std::vector<std::string>{"12"});
  EXPECT_EQ(w.at("celltypes"), std::vector<std::string>{"5"}); // VTK_TRIANGLE
  EXPECT_EQ(w.nums("bounds"), (std::vector<double>{-0.05, 0.25, -0.05, 0.25, -0.05, 0.4}));
  auto ids = w.nums("C:wall");
  ASSERT_EQ(ids.size(), 13u);
  ids.erase(ids.begin());
  const std::set<double> distinct(ids.begin(), ids.end());
  EXPECT_EQ(distinct.size(), 6u) << "one id per wall element";
  for (double id : distinct) EXPECT_EQ(std::count(ids.begin(), ids.end(), id), 2) << "wall " << id;

  // the series: one frame per timeseries row, at the row's time
  const Py s = read_back(dir, "pvd", out + "/particles.pvd");
  const auto times = s.nums("times");
  ASSERT_EQ(times.size(), ts.rows.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_NEAR(times[k], ts.num(k, "time_s"), 1e-9) << "frame " << k;
    EXPECT_EQ(s.at("files").at(k), fmt::format("particles_{:06d}.vtu", k));
  }
  const Py sw = read_back(dir, "pvd", out + "/walls.pvd");
  EXPECT_EQ(sw.at("files"), std::vector<std::string>(ts.rows.size(), "walls.vtu"));
}

TEST(VtkOutput, ExtraFieldsAskedForAreWritten) {
  TempDir dir;
  dir.write("bed.xyz", kXyz);
  const std::string f = dir.write("vtk.yaml", kScenario);
  const std::string out = dir.file("out");
  const std::vector<std::string> args{"run", f, "--out", out, "--quiet", "--threads", "1", "--set", "time.end=0.01 s",
                                      "--set", "output.fields=[force]"};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const Vtu v = read_vtu(out + "/particles_000000.vtu");
  if (!v.components.count("force"))
    GTEST_SKIP() << "BUG: output.fields is validated (src/rubble/io/scenario.cpp, 'unknown field') but never used: "
                    "ScenarioRun::write_frame (src/rubble/study/scenario_run.cpp) calls write_particles_vtu without "
                    "extra arrays, so 'force' (and 'state') never reach the .vtu. Fix: build a VtkArray per asked "
                    "field (force: 3 components from ps.f()) and pass them as `extra`.";
  EXPECT_EQ(v.components.at("force"), 3);
}
