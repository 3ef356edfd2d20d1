#include <catch2/catch.hpp>

#include "underride/common/case_values.hpp"

using namespace underride;

namespace {
Schema TestSchema() {
  toml::Value one;
  one.data = 1.0;
  Schema s;
  s.Add({"damper.damping_ratio", KeyType::kNumber, "", "xi_c", one, {}});
  s.Add({"damper.coefficient", KeyType::kNumber, "N*s/m", "C", std::nullopt, {}});
  s.Add({"damper.moment", KeyType::kString, "", "moment", std::nullopt, {"virtual_work", "thesis_l1"}});
  s.Add({"car.mass", KeyType::kNumber, "kg", "m_c", one, {}});
  return s;
}
}  // namespace

TEST_CASE("Case values: unknown keys get the location and the nearest valid key", "[case]") {
  const Schema s = TestSchema();
  CaseValues v(&s);
  try {
    v.Apply(toml::Parse("[damper]\ndamping_ration = 0.3\n", "my.toml"));
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string m = e.what();
    CHECK(m.find("my.toml:2") != std::string::npos);
    CHECK(m.find("'damper.damping_ration'") != std::string::npos);
    CHECK(m.find("did you mean 'damper.damping_ratio'") != std::string::npos);
  }
  try {
    v.Apply(toml::Parse("[vehicle]\nmass = 3\n", "sec.toml"));
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("did you mean 'car.mass'") != std::string::npos);
  }
}

TEST_CASE("Case values: a typo in the section finds its own section, not the first with that leaf", "[case]") {
  Schema s;
  for (const char* k : {"springs.torque_box.clearance_mm", "springs.front_frame.clearance_mm",
                        "springs.radiator.clearance_mm"})
    s.Add({k, KeyType::kNumber, "mm", k, std::nullopt, {}});
  CHECK(s.Nearest("springs.radiatr.clearance_mm") == "springs.radiator.clearance_mm");
  CHECK(s.Nearest("springs.frontframe.clearance_mm") == "springs.front_frame.clearance_mm");
  CHECK(s.Nearest("radiator.clearance_mm") == "springs.radiator.clearance_mm");
}

TEST_CASE("Case values: types, choices and defaults", "[case]") {
  const Schema s = TestSchema();
  CaseValues v(&s);
  CHECK(v.Number("car.mass") == 1.0);  // default
  CHECK_THROWS_WITH(v.Apply(toml::Parse("[car]\nmass = \"heavy\"\n", "t.toml")),
                    Catch::Contains("t.toml:2") && Catch::Contains("expected a number in kg"));
  CHECK_THROWS_WITH(v.ApplyAssignment("damper.moment=l1"), Catch::Contains("one of virtual_work, thesis_l1"));
  CHECK_THROWS_WITH(v.ApplyAssignment("car.mass"), Catch::Contains("section.key=value"));
  v.ApplyAssignment("car.mass=1200");
  CHECK(v.Number("car.mass") == 1200.0);
  CHECK(v.Where("car.mass").origin.find("--set") != std::string::npos);
  CHECK_THROWS_WITH(v.Number("damper.coefficient"), Catch::Contains("required key is missing"));
  CHECK(EditDistance("kitten", "sitting") == 3);
  const std::string resolved = v.ToToml();
  CHECK(resolved.find("[car]\nmass = 1200") != std::string::npos);
}
