// The corpus of bad inputs (tests/bad-inputs/README.md): every case file is refused by
// `rubble check` and by the command that would use it (run, study, calibrate) with exit 2, a
// message holding the case's expected words (the file and line or option, the key, the value),
// the same message from both, and no output folder left behind.
#include <algorithm>
#include <regex>

#include "regression_support.hpp"

namespace rubble::regression {
namespace {

const fs::path kCorpus = fs::path(kSource) / "tests" / "bad-inputs";

struct Case {
  std::string name;
  fs::path file;
  std::vector<std::string> expect, commands, args;
};

std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (true) {
    const std::size_t b = s.find(sep, a);
    std::string part = s.substr(a, b == std::string::npos ? std::string::npos : b - a);
    part.erase(0, part.find_first_not_of(' '));
    part.erase(part.find_last_not_of(' ') + 1);
    if (!part.empty()) out.push_back(part);
    if (b == std::string::npos) break;
    a = b + sep.size();
  }
  return out;
}

Case read_case(const fs::path& file) {
  Case c;
  c.name = file.stem().string();
  c.file = file;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && line.rfind("# ", 0) == 0) {
    const std::string body = line.substr(2);
    auto value = [&](const char* key) { return body.substr(std::string(key).size()); };
    if (body.rfind("expect:", 0) == 0) c.expect = split(value("expect:"), "|");
    if (body.rfind("commands:", 0) == 0) c.commands = split(value("commands:"), " ");
    if (body.rfind("args:", 0) == 0) {
      std::string a = value("args:");
      for (std::size_t p; (p = a.find("{data}")) != std::string::npos;) a.replace(p, 6, (kCorpus / "data").string());
      c.args = split(a, " ");
    }
  }
  return c;
}

std::vector<Case> corpus() {
  std::vector<Case> out;
  for (const auto& e : fs::directory_iterator(kCorpus / "cases"))
    if (e.path().extension() == ".yaml") out.push_back(read_case(e.path()));
  std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.name < b.name; });
  return out;
}

/// The error message of an output: spdlog's "[error] ..." line without its time stamp, or the
/// command line's "rubble: ..." line.
std::string message_of(const std::string& output) {
  std::istringstream in(output);
  std::string line, msg;
  while (std::getline(in, line)) {
    const auto e = line.find("[error] ");
    if (e != std::string::npos) msg = line.substr(e + 8);
    else if (line.rfind("rubble: ", 0) == 0) msg = line;
  }
  return msg;
}

// gtest prints a failing parameter with this, instead of its bytes
void PrintTo(const Case& c, std::ostream* os) { *os << c.file.string(); }

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, RefusedWithExit2AndTheSameMessageFromCheckAndTheCommand) {
  const Case& c = GetParam();
  ASSERT_FALSE(c.expect.empty()) << c.file << ": no '# expect:' line";
  ASSERT_FALSE(c.commands.empty()) << c.file << ": no '# commands:' line";
  TempDir dir;
  std::vector<std::string> messages;
  for (const auto& cmd : c.commands) {
    SCOPED_TRACE(cmd);
    const std::string out = dir.file("out-" + cmd);
    std::vector<std::string> a{cmd, c.file.string()};
    a.insert(a.end(), c.args.begin(), c.args.end());
    if (cmd != "check") {
      a.push_back("--out");
      a.push_back(out);
    }
    const Result r = run(dir, a);
    EXPECT_EQ(r.code, 2) << describe(a, r);
    const std::string msg = message_of(r.output);
    EXPECT_FALSE(msg.empty()) << "no error message in: " << r.output;
    for (const auto& w : c.expect) EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' in: " << msg;
    EXPECT_FALSE(fs::exists(out)) << "nothing may be written for a refused input";
    messages.push_back(msg);
  }
  for (std::size_t k = 1; k < messages.size(); ++k)
    EXPECT_EQ(messages[k], messages[0]) << c.commands[k] << " and " << c.commands[0] << " must refuse alike";
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) { return test_name(info.param.name); }

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(corpus()), case_name);

} // namespace
} // namespace rubble::regression
