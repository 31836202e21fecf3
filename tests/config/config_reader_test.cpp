// ConfigReader: types, ranges, finiteness, required/optional keys, sections, unknown keys, file and syntax errors.
#include "vinav/eval/config/config_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "config_test_utils.h"
#include "test_utils.h"

namespace vinav {
namespace {

using test::catch_input_error;
using test::write_temp;

TEST(Bounds, DescribesAndContains) {
  EXPECT_EQ(Bounds::closed(0, 1).describe(), "in [0, 1]");
  EXPECT_EQ(Bounds::open_closed(0, 1).describe(), "in (0, 1]");
  EXPECT_EQ(Bounds::positive().describe(), "> 0");
  EXPECT_EQ(Bounds::at_least(0.5).describe(), ">= 0.5");
  EXPECT_EQ(Bounds::any().describe(), "");
  EXPECT_TRUE(Bounds::closed(0, 1).contains(0.0));
  EXPECT_TRUE(Bounds::closed(0, 1).contains(1.0));
  EXPECT_FALSE(Bounds::open_closed(0, 1).contains(0.0));
  EXPECT_TRUE(Bounds::open_closed(0, 1).contains(1.0));
  EXPECT_FALSE(Bounds::positive().contains(0.0));
  EXPECT_FALSE(Bounds::any().contains(std::nan("")));
}

TEST(ConfigReader, ReadsTypedValuesAndKeepsDefaultsOfAbsentKeys) {
  auto r = ConfigReader::parse(
      "ratio: 0.75\ncount: -3\nplus: +2.5e-1\nhalf: .5\nflag: true\noff: false\nname: sift\n"
      "size: 12\n",
      "x.yaml");
  double ratio = 0, plus = 0, half = 0, absent = 42.0;
  int count = 0;
  std::size_t size = 0;
  bool flag = false, off = true;
  std::string name;
  EXPECT_TRUE(r.get("ratio", ratio, Bounds::closed(0, 1)));
  EXPECT_TRUE(r.get("count", count));
  EXPECT_TRUE(r.get("plus", plus));
  EXPECT_TRUE(r.get("half", half));
  EXPECT_TRUE(r.get("flag", flag));
  EXPECT_TRUE(r.get("off", off));
  EXPECT_TRUE(r.get("name", name, {"sift", "orb"}));
  EXPECT_TRUE(r.get("size", size, 1, 100));
  EXPECT_FALSE(r.get("absent", absent));
  EXPECT_DOUBLE_EQ(ratio, 0.75);
  EXPECT_EQ(count, -3);
  EXPECT_DOUBLE_EQ(plus, 0.25);
  EXPECT_DOUBLE_EQ(half, 0.5);
  EXPECT_TRUE(flag);
  EXPECT_FALSE(off);
  EXPECT_EQ(name, "sift");
  EXPECT_EQ(size, 12u);
  EXPECT_EQ(absent, 42.0);
  EXPECT_NO_THROW(r.finish());
  EXPECT_EQ(r.absent_keys(), std::vector<std::string>{"absent"});
}

TEST(ConfigReader, WrongTypeNamesFileLineKeyAndExpectation) {
  auto r = ConfigReader::parse("frontend:\n  # comment\n  ratio: abc\n", "config/pipelines/x.yaml");
  double ratio = 0.8;
  const InputError e =
      catch_input_error([&] { r.section("frontend").get("ratio", ratio, Bounds::closed(0, 1)); });
  EXPECT_EQ(e.file(), "config/pipelines/x.yaml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_STREQ(e.what(), "config/pipelines/x.yaml:3: key 'frontend.ratio': expected a number in [0, 1], got 'abc'");
  EXPECT_EQ(ratio, 0.8);  // unchanged on error
}

TEST(ConfigReader, RejectsOutOfRangeNumbers) {
  auto r = ConfigReader::parse("a: 1.5\nb: 0\nc: -1e-9\n", "x.yaml");
  double v = 0;
  InputError e = catch_input_error([&] { r.get("a", v, Bounds::closed(0, 1)); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.detail(), "key 'a': expected a number in [0, 1], got '1.5'");
  e = catch_input_error([&] { r.get("b", v, Bounds::positive()); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.detail(), "key 'b': expected a number > 0, got '0'");
  e = catch_input_error([&] { r.get("c", v, Bounds::non_negative()); });
  EXPECT_EQ(e.detail(), "key 'c': expected a number >= 0, got '-1e-9'");
  EXPECT_NO_THROW(r.get("b", v, Bounds::non_negative()));  // boundary included
}

TEST(ConfigReader, RejectsNonFiniteValues) {
  auto r = ConfigReader::parse("a: .nan\nb: .inf\nc: -.inf\nd: 1e999\ne: nan\nf: [1, .nan]\n", "x.yaml");
  double v = 0;
  float f = 0;
  for (const char* key : {"a", "b", "c", "d", "e"}) {
    const InputError e = catch_input_error([&] { r.get(key, v); });
    EXPECT_NE(e.detail().find("expected a number"), std::string::npos) << key << ": " << e.what();
  }
  EXPECT_NE(catch_input_error([&] { r.get("a", v); }).detail().find("(values must be finite)"), std::string::npos);
  EXPECT_NE(catch_input_error([&] { r.get("b", f); }).detail().find("(values must be finite)"), std::string::npos);
  std::vector<double> list;
  const InputError e = catch_input_error([&] { r.get_vector("f", list); });
  EXPECT_EQ(e.detail(), "key 'f[1]': expected a number, got '.nan' (values must be finite)");
  EXPECT_EQ(e.line(), 6);
}

TEST(ConfigReader, FloatRangeIsCheckedBeforeNarrowing) {
  auto r = ConfigReader::parse("a: 1e300\nb: 0.25\n", "x.yaml");
  float f = 0;
  EXPECT_THROW(r.get("a", f), InputError);
  EXPECT_TRUE(r.get("b", f));
  EXPECT_EQ(f, 0.25f);
}

TEST(ConfigReader, QuotedScalarsAreStringsNotNumbersOrBools) {
  auto r = ConfigReader::parse("a: \"1.5\"\nb: 'true'\nc: '3'\nd: \"sift\"\n", "x.yaml");
  double v = 0;
  bool b = false;
  int i = 0;
  std::string s;
  EXPECT_EQ(catch_input_error([&] { r.get("a", v); }).detail(),
            "key 'a': expected a number, got the quoted string '1.5'");
  EXPECT_EQ(catch_input_error([&] { r.get("b", b); }).detail(),
            "key 'b': expected true or false, got the quoted string 'true'");
  EXPECT_THROW(r.get("c", i), InputError);
  EXPECT_TRUE(r.get("d", s));
  EXPECT_EQ(s, "sift");
}

TEST(ConfigReader, IntegersMustBeWholeAndInRange) {
  auto r = ConfigReader::parse("a: 1.5\nb: 12abc\nc: 101\nd: 99999999999999999999\ne: 0x10\nf: 7\n", "x.yaml");
  int v = 0;
  EXPECT_EQ(catch_input_error([&] { r.get("a", v, 0, 100); }).detail(),
            "key 'a': expected an integer in [0, 100], got '1.5'");
  EXPECT_THROW(r.get("b", v), InputError);
  EXPECT_EQ(catch_input_error([&] { r.get("c", v, 0, 100); }).detail(),
            "key 'c': expected an integer in [0, 100], got '101'");
  EXPECT_THROW(r.get("d", v), InputError);
  EXPECT_THROW(r.get("e", v), InputError);
  std::uint8_t small = 0;
  auto r2 = ConfigReader::parse("a: 300\nb: -1\n", "x.yaml");
  EXPECT_THROW(r2.get("a", small), InputError);  // the type's own range is the default
  unsigned u = 0;
  EXPECT_THROW(r2.get("b", u), InputError);
  EXPECT_TRUE(r.get("f", v, 1));
  EXPECT_EQ(v, 7);
}

TEST(ConfigReader, BooleansAreExactlyTrueOrFalse) {
  auto r = ConfigReader::parse("a: yes\nb: 1\nc: on\nd: True\n", "x.yaml");
  bool b = false;
  EXPECT_EQ(catch_input_error([&] { r.get("a", b); }).detail(), "key 'a': expected true or false, got 'yes'");
  EXPECT_THROW(r.get("b", b), InputError);
  EXPECT_THROW(r.get("c", b), InputError);
  EXPECT_TRUE(r.get("d", b));
  EXPECT_TRUE(b);
}

TEST(ConfigReader, StringsAndEnumsFromAllowedValues) {
  enum class Mode { Off, Global, PerGroup };
  auto r = ConfigReader::parse("detector: surf\nfading: per_group\nbad: [1, 2]\nnull_value:\n", "x.yaml");
  std::string s = "sift";
  EXPECT_EQ(catch_input_error([&] { r.get("detector", s, {"sift", "orb"}); }).detail(),
            "key 'detector': expected one of 'sift', 'orb', got 'surf'");
  EXPECT_EQ(s, "sift");
  Mode m = Mode::Off;
  EXPECT_TRUE(r.get_enum("fading", m, {{"off", Mode::Off}, {"global", Mode::Global}, {"per_group", Mode::PerGroup}}));
  EXPECT_EQ(m, Mode::PerGroup);
  EXPECT_EQ(catch_input_error([&] { r.get("bad", s); }).detail(), "key 'bad': expected a string, got a list");
  EXPECT_EQ(catch_input_error([&] { r.get("null_value", s); }).detail(),
            "key 'null_value': expected a string, got nothing (null)");
}

TEST(ConfigReader, ArraysVectorsAndMatrices) {
  auto r = ConfigReader::parse(
      "d: [0.1, -0.2, 0, 0, 0.3]\n"
      "short: [1, 2]\n"
      "items:\n"
      "  - 1\n"
      "  - x\n"
      "m:\n"
      "  - [1, 0]\n"
      "  - [0, 1, 2]\n"
      "good: [[1, 2], [3, 4]]\n"
      "neg: [1, -2]\n",
      "x.yaml");
  std::array<double, 5> d{};
  EXPECT_TRUE(r.get_array("d", d));
  EXPECT_DOUBLE_EQ(d[1], -0.2);
  EXPECT_DOUBLE_EQ(d[4], 0.3);
  std::array<double, 3> three{};
  EXPECT_EQ(catch_input_error([&] { r.get_array("short", three); }).detail(),
            "key 'short': expected a list of 3 numbers, got a list of 2");
  std::vector<double> v;
  const InputError item = catch_input_error([&] { r.get_vector("items", v); });
  EXPECT_EQ(item.line(), 5);  // the item's own line
  EXPECT_EQ(item.detail(), "key 'items[1]': expected a number, got 'x'");
  Eigen::MatrixXd m;
  const InputError row = catch_input_error([&] { r.get_matrix("m", m, 2, 2); });
  EXPECT_EQ(row.line(), 8);
  EXPECT_NE(row.detail().find("row 1 is a list of 3"), std::string::npos) << row.what();
  EXPECT_TRUE(r.get_matrix("good", m, 2, 2));
  EXPECT_EQ(m(1, 0), 3.0);
  EXPECT_EQ(catch_input_error([&] { r.get_vector("neg", v, Bounds::non_negative()); }).detail(),
            "key 'neg[1]': expected a number >= 0, got '-2'");
  EXPECT_THROW(r.get_array("d", three), InputError);
}

TEST(ConfigReader, RequiredKeysMustBePresent) {
  auto r = ConfigReader::parse("a: 1\nsec:\n  b: 2\n", "x.yaml");
  double v = 0;
  InputError e = catch_input_error([&] { r.require("missing", v); });
  EXPECT_EQ(e.line(), 0);
  EXPECT_STREQ(e.what(), "x.yaml: missing required key 'missing'");
  e = catch_input_error([&] { r.section("sec").require("c", v); });
  EXPECT_EQ(e.line(), 2);  // the section's line
  EXPECT_EQ(e.detail(), "missing required key 'sec.c' in section 'sec'");
  EXPECT_NO_THROW(r.require("a", v, Bounds::positive()));
  EXPECT_EQ(v, 1.0);
  EXPECT_THROW(r.require_section("nope"), InputError);
}

TEST(ConfigReader, SectionsNestAndAbsentSectionsKeepDefaults) {
  auto r = ConfigReader::parse("vo:\n  keyframe:\n    min_translation: 0.05\nflat: 3\n", "x.yaml");
  ConfigReader& kf = r.section("vo").section("keyframe");
  EXPECT_EQ(kf.prefix(), "vo.keyframe");
  double t = 0, rot = 5.0;
  EXPECT_TRUE(kf.get("min_translation", t, Bounds::positive()));
  EXPECT_FALSE(kf.get("min_rotation_deg", rot));
  EXPECT_EQ(rot, 5.0);
  EXPECT_EQ(&r.section("vo"), &r.section("vo"));  // the same reader twice
  ConfigReader& absent = r.section("filter");
  double q = 1.0;
  EXPECT_FALSE(absent.get("q", q));
  EXPECT_EQ(q, 1.0);
  EXPECT_EQ(catch_input_error([&] { r.section("flat"); }).detail(),
            "key 'flat': expected a map of keys (a section), got '3'");
  r.accept("flat");
  EXPECT_NO_THROW(r.finish());
  const std::vector<std::string> absent_keys = r.absent_keys();
  EXPECT_EQ(absent_keys, (std::vector<std::string>{"filter", "vo.keyframe.min_rotation_deg", "filter.q"}));
}

TEST(ConfigReader, FinishRejectsUnknownKeysWithLineAndSuggestion) {
  auto r = ConfigReader::parse(
      "ratio: 0.8\n"
      "frontend:\n"
      "  detector: sift\n"
      "  max_featrues: 1000\n"
      "typo_top: 1\n"
      "other: 2\n",
      "config/pipelines/x.yaml");
  double ratio = 0;
  r.get("ratio", ratio);
  std::string det;
  int max_features = 0;
  r.section("frontend").get("detector", det);
  r.section("frontend").get("max_features", max_features);
  const InputError e = catch_input_error([&] { r.finish(); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.detail(),
            "unknown key 'frontend.max_featrues' (did you mean 'frontend.max_features'?); also unknown: "
            "'typo_top' (line 5), 'other' (line 6)");
}

TEST(ConfigReader, NoSuggestionForUnrelatedKeys) {
  auto r = ConfigReader::parse("ratio: 0.8\nzzzzzzzz: 1\n", "x.yaml");
  double v = 0;
  r.get("ratio", v);
  EXPECT_EQ(catch_input_error([&] { r.finish(); }).detail(), "unknown key 'zzzzzzzz'");
}

TEST(ConfigReader, DuplicateKeysAreErrors) {
  const InputError e = catch_input_error([] { ConfigReader::parse("a: 1\nb: 2\na: 3\n", "x.yaml"); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.detail(), "key 'a': given twice (first on line 1)");
  EXPECT_THROW(ConfigReader::parse("s:\n  k: 1\n  k: 2\n", "x.yaml").section("s"), InputError);
}

TEST(ConfigReader, FileErrors) {
  InputError e = catch_input_error([] { ConfigReader::open("/nonexistent/vinav/config.yaml"); });
  EXPECT_EQ(e.line(), 0);
  EXPECT_STREQ(e.what(), "/nonexistent/vinav/config.yaml: config file not found");
  e = catch_input_error([] { ConfigReader::open(write_temp("empty.yaml", "# only a comment\n")); });
  EXPECT_NE(e.detail().find("the file is empty"), std::string::npos);
  e = catch_input_error([] { ConfigReader::open(write_temp("list.yaml", "- 1\n- 2\n")); });
  EXPECT_EQ(e.detail(), "the top level must be a map of keys (key: value lines), got a list");
  e = catch_input_error([] { ConfigReader::open(write_temp("scalar.yaml", "just text\n")); });
  EXPECT_NE(e.detail().find("got 'just text'"), std::string::npos);
  const std::filesystem::path dir = write_temp("x", "").parent_path();
  EXPECT_THROW(ConfigReader::open(dir), InputError);
}

TEST(ConfigReader, SyntaxErrorsCarryYamlCppLineAndColumn) {
  // Line 3 opens a flow list that is never closed; line 5 has a bad indentation.
  InputError e = catch_input_error([] { ConfigReader::parse("a: 1\nb: 2\nc: [1, 2\nd: 4\n", "bad.yaml"); });
  EXPECT_EQ(e.file(), "bad.yaml");
  EXPECT_GE(e.line(), 3);
  EXPECT_NE(e.detail().find("YAML syntax error at column"), std::string::npos) << e.what();
  e = catch_input_error([] { ConfigReader::open(test::data_path("config/syntax_error.yaml")); });
  EXPECT_EQ(e.line(), 5);
  EXPECT_NE(e.detail().find("YAML syntax error"), std::string::npos) << e.what();
}

TEST(ConfigReader, PathsAreRelativeToTheConfigFile) {
  auto r = ConfigReader::parse("cam: ../cameras/tum_fr1.yaml\nabs: /tmp/x.yaml\nempty: ''\n",
                               "/repo/config/pipelines/default.yaml");
  std::filesystem::path p;
  EXPECT_TRUE(r.get_path("cam", p));
  EXPECT_EQ(p, std::filesystem::path("/repo/config/cameras/tum_fr1.yaml"));
  EXPECT_TRUE(r.get_path("abs", p));
  EXPECT_EQ(p, std::filesystem::path("/tmp/x.yaml"));
  EXPECT_THROW(r.get_path("empty", p), InputError);
}

TEST(ConfigReader, KeysMustBeScalars) {
  EXPECT_THROW(ConfigReader::parse("? [a, b]\n: 1\n", "x.yaml"), InputError);
}

}  // namespace
}  // namespace vinav
