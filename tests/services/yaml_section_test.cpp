#include "srq/services/yaml_section.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "srq/base/errors.hpp"

namespace srq::config {
namespace {

// Runs f, expects exception E whose message contains every string in `parts`.
template <typename E, typename F>
void expectError(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const auto& part : parts) {
      EXPECT_NE(msg.find(part), std::string::npos)
          << "message '" << msg << "' lacks '" << part << "'";
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

constexpr const char* kConfig = R"(
risk:
  srq:
    horizon_s: 3.0
    v_max_mps: 13.9
    lanes: [1, 2]
  cells:
    - name: a
      size_m: 0.5
    - name: b
      size_m: 1.0
)";

TEST(YamlSection, ReadsValuesAndKeepsDefaults) {
  Section root = Section::fromString(kConfig, "srq.yaml");
  Section risk = root.child("risk");
  Section srq = risk.child("srq");
  double horizon_s = 0.0;
  double v_max_mps = 0.0;
  double missing = 7.5;
  srq.get("horizon_s", horizon_s);
  srq.get("v_max_mps", v_max_mps);
  srq.get("not_there", missing);
  EXPECT_EQ(horizon_s, 3.0);
  EXPECT_EQ(v_max_mps, 13.9);
  EXPECT_EQ(missing, 7.5);  // absent keys keep their default
  EXPECT_EQ(srq.require<std::vector<int>>("lanes"), (std::vector<int>{1, 2}));
  EXPECT_EQ(srq.path(), "risk.srq");
  EXPECT_EQ(srq.keyPath("horizon_s"), "risk.srq.horizon_s");
  EXPECT_NO_THROW(srq.finish());

  const auto cells = risk.children("cells");
  ASSERT_EQ(cells.size(), 2U);
  EXPECT_EQ(cells[1].path(), "risk.cells[1]");
  // An absent child is an empty section that accepts nothing and rejects nothing.
  Section absent = root.child("mapping");
  double d = 1.0;
  absent.get("x", d);
  EXPECT_EQ(d, 1.0);
  EXPECT_NO_THROW(absent.finish());
}

TEST(YamlSection, UnknownKeysAreRejectedWithTheirPath) {
  Section root = Section::fromString(kConfig, "srq.yaml");
  Section risk = root.child("risk");
  Section srq = risk.child("srq");
  double horizon_s = 0.0;
  srq.get("horizon_s", horizon_s);  // v_max_mps and lanes are never read
  expectError<ConfigError>([&] { srq.finish(); },
                           {"srq.yaml", "risk.srq.v_max_mps", "risk.srq.lanes", "unknown"});
  // The misspelling case (Autoware once shipped `aax_decel`): a key nobody reads must not pass
  // silently.
  Section typo = Section::fromString("planner:\n  aax_decel: 2.0\n", "p.yaml");
  Section planner = typo.child("planner");
  double max_decel = 3.0;
  planner.get("max_decel", max_decel);
  expectError<ConfigError>([&] { planner.finish(); }, {"p.yaml", "planner.aax_decel"});
  // Top level: a section never opened is unknown too.
  Section top = Section::fromString("risk: {}\nextra: 1\n", "t.yaml");
  (void)top.child("risk");
  expectError<ConfigError>([&] { top.finish(); }, {"t.yaml", "extra"});
}

// Found with tests/fuzz (fuzz_srq_config, fuzz_eval_config): a map or list used as a key made
// finish() throw YAML::TypedBadConversion (not an srq error) while listing the unknown keys.
TEST(YamlSection, NonScalarKeysAreUnknownKeys) {
  Section root = Section::fromString("mapping: {{}}\n", "m.yaml");
  Section mapping = root.child("mapping");
  expectError<ConfigError>([&] { mapping.finish(); }, {"m.yaml", "unknown", "mapping.{}"});
  Section top = Section::fromString("[1, 2]: 3\nrisk: {}\n", "t.yaml");
  (void)top.child("risk");
  expectError<ConfigError>([&] { top.finish(); }, {"t.yaml", "unknown", "[1, 2]"});
}

TEST(YamlSection, WrongTypesNameTheKey) {
  Section root = Section::fromString("a:\n  speed_mps: fast\n  sub: 3\n  list: 4\n", "w.yaml");
  Section a = root.child("a");
  double speed_mps = 0.0;
  expectError<ConfigError>([&] { a.get("speed_mps", speed_mps); },
                           {"w.yaml", "a.speed_mps", "wrong type"});
  expectError<ConfigError>([&] { (void)a.child("sub"); }, {"w.yaml", "a.sub", "map"});
  expectError<ConfigError>([&] { (void)a.children("list"); }, {"w.yaml", "a.list", "list"});
  expectError<ConfigError>([&] { (void)a.require<double>("horizon_s"); },
                           {"w.yaml", "a.horizon_s", "required"});
  // A non-map where a section is expected.
  expectError<ConfigError>([&] { Section s(YAML::Load("[1, 2]"), "x", "l.yaml"); },
                           {"l.yaml", "x"});
}

TEST(YamlSection, FileErrorsAreParseErrorsNamingTheFile) {
  const std::string missing = "/nonexistent/dir/srq_config.yaml";
  expectError<ParseError>([&] { (void)Section::fromFile(missing); }, {missing});
  expectError<ParseError>([&] { (void)Section::fromString("a: [1, 2\n", "bad.yaml"); },
                          {"bad.yaml"});
  // The shipped config parses.
  EXPECT_NO_THROW(
      (void)Section::fromFile(std::string(SRQ_SOURCE_DIR) + "/services/config/srq.yaml"));
}

}  // namespace
}  // namespace srq::config
