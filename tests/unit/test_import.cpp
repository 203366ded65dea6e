// A user's own packing, MODEL.md section 5 step 4: the CSV reader with its
// unit header, the exact round trip, errors naming file:line, and the
// placement of an imported packing in its cylinder.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/core/units.hpp"
#include "cgdem/io/params.hpp"
#include "cgdem/prepare/import.hpp"
#include "cgdem/prepare/packing.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "support.hpp"

namespace cgdem {
namespace {

using test::near;

/// A fresh directory for this test's files.
std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   (std::string("cgdem_import_") + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path write_text(const std::string& name, const std::string& text) {
  const auto path = scratch_dir() / name;
  std::ofstream(path) << text;
  return path;
}

/// The message of the InputError that reading `text` throws ("" if none).
std::string error_of(const std::string& text) {
  const auto path = write_text("bad.csv", text);
  try {
    (void)read_packing_csv(path, UnitSystem{});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Import, WriteThenReadRoundTripsExactly) {
  PackingOptions o;
  o.phi = 0.5;
  o.seed = 11;
  const Particles p = grow_packing({6.0, 6.0, 6.0}, o);
  const auto path = scratch_dir() / "packing.csv";
  write_packing_csv(path, p);
  const Particles q = read_packing_csv(path, UnitSystem{});
  ASSERT_EQ(q.size(), p.size());
  EXPECT_EQ(std::memcmp(q.position.data(), p.position.data(), p.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(q.diameter.data(), p.diameter.data(), p.size() * sizeof(double)), 0);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q.id[i], i);
}

TEST(Import, MillimetresAreConvertedToScaledUnits) {
  const UnitSystem units;  // D = 200.9 um
  const auto path = write_text("mm.csv",
                               "# from a tomography\n"
                               "\n"
                               "x [mm],y [mm],z [mm],diameter [mm]\r\n"
                               "0.2009,-0.4018,1.0,0.2009\r\n"
                               "+1e-1, 0 ,  0.5 ,0.19\n");
  const Particles p = read_packing_csv(path, units);
  ASSERT_EQ(p.size(), 2u);
  // 1 D = 0.2009 mm, so 0.2009 mm -> 1 (to rounding of the conversion).
  EXPECT_TRUE(near(p.position[0].x, 1.0, 1e-14));
  EXPECT_TRUE(near(p.position[0].y, -2.0, 1e-14));
  EXPECT_TRUE(near(p.position[0].z, 1.0 / 0.2009, 1e-14));
  EXPECT_TRUE(near(p.diameter[0], 1.0, 1e-14));
  EXPECT_TRUE(near(p.position[1].x, 0.1 / 0.2009, 1e-14));
  EXPECT_TRUE(near(p.diameter[1], 0.19 / 0.2009, 1e-14));
  EXPECT_EQ(p.mass[1], p.diameter[1] * p.diameter[1] * p.diameter[1]);
}

TEST(Import, OneUnitAppliesToAllColumnsAndColumnsMayBeReordered) {
  const Particles a = read_packing_csv(
      write_text("once.csv", "diameter,z,y,x [um]\n200.9,401.8,0,-200.9\n"), UnitSystem{});
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(near(a.position[0].x, -1.0, 1e-14));
  EXPECT_TRUE(near(a.position[0].y, 0.0, 0.0, 1e-15));
  EXPECT_TRUE(near(a.position[0].z, 2.0, 1e-14));
  EXPECT_TRUE(near(a.diameter[0], 1.0, 1e-14));
  // Different units per column.
  const Particles b = read_packing_csv(
      write_text("mixed.csv", "X [mm],Y [um],Z [m],Diameter [um]\n0.2009,200.9,0.0002009,200.9\n"),
      UnitSystem{});
  EXPECT_TRUE(near(b.position[0].x, 1.0, 1e-14));
  EXPECT_TRUE(near(b.position[0].y, 1.0, 1e-14));
  EXPECT_TRUE(near(b.position[0].z, 1.0, 1e-14));
  // No unit: scaled units.
  const Particles c = read_packing_csv(write_text("scaled.csv", "x,y,z,diameter\n1,2,3,1.01\n"),
                                       UnitSystem{});
  EXPECT_EQ(c.position[0], (Vec3{1.0, 2.0, 3.0}));
  EXPECT_EQ(c.diameter[0], 1.01);
}

TEST(Import, BadFilesNameTheFileAndLine) {
  struct Case {
    const char* text;
    const char* line;     // the ":N:" expected in the message
    const char* reason;   // a word of the reason
  };
  const Case cases[] = {
      {"# c\nx,y,diameter\n1,2,3\n", ":2:", "missing column 'z'"},
      {"x,y,z,diameter\n1,2,3,1\n1,two,3,1\n", ":3:", "'two' is not a finite number"},
      {"x,y,z,diameter\n1,2,3,1\n1,2,3,\n", ":3:", "not a finite number"},
      {"x,y,z,diameter\n1,2,3,nan\n", ":2:", "not a finite number"},
      {"x [mm],y [mm],z [mm],diameter [furlong]\n1,2,3,1\n", ":1:", "bad unit"},
      {"x [kg],y [kg],z [kg],diameter [kg]\n1,2,3,1\n", ":1:", "not a length"},
      {"x [mm,y,z,diameter\n1,2,3,1\n", ":1:", "bad column"},
      {"x,y,z,diameter\n\n1,2,3,-1\n", ":3:", "diameter must be positive"},
      {"x,y,z,diameter\n1,2,3,0\n", ":2:", "diameter must be positive"},
      {"x,y,z,diameter\n1,2,3\n", ":2:", "expected 4 values"},
      {"x,y,z,diameter\n1,2,3,1,5\n", ":2:", "expected 4 values"},
      {"x,y,z,diameter,id\n", ":1:", "unknown column 'id'"},
      {"x,y,z,z,diameter\n", ":1:", "given twice"},
      {"x [mm],y [mm],z,diameter\n1,2,3,1\n", ":1:", "every column or on one"},
      {"# only a comment\n", ":1:", "no header"},
      {"x,y,z,diameter\n", ":1:", "no beads"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of(c.text);
    EXPECT_NE(msg.find("bad.csv" + std::string(c.line)), std::string::npos)
        << c.text << " -> " << msg;
    EXPECT_NE(msg.find(c.reason), std::string::npos) << c.text << " -> " << msg;
  }
  // A missing file names the file.
  try {
    (void)read_packing_csv(scratch_dir() / "none.csv", UnitSystem{});
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("none.csv"), std::string::npos) << e.what();
  }
}

TEST(Import, PlaceImportedCentresThePackingOnTheAxisOnTheFloor) {
  Particles p;
  p.add(0, {10.0, 20.0, 5.0}, 1.0);
  p.add(1, {14.0, 20.0, 5.0}, 1.0);
  p.add(2, {12.0, 23.0, 9.0}, 2.0);
  const Cylinder c = place_imported(p);
  // Bounding box of the spheres: x in [9.5, 14.5], y in [19.5, 24], z from 4.5.
  EXPECT_EQ(p.position[0], (Vec3{-2.0, -1.75, 0.5}));
  EXPECT_EQ(p.position[2], (Vec3{0.0, 1.25, 4.5}));
  EXPECT_TRUE(near(c.radius, std::hypot(2.0, 1.75) + 0.5, 1e-15));
  EXPECT_TRUE(near(c.height, 5.5, 1e-15));
}

TEST(Import, PrepareSampleFromAFileKeepsEveryBeadInItsOwnCylinder) {
  PackingOptions o;
  o.phi = 0.55;
  o.seed = 2;
  const Particles packing = grow_packing({8.0, 8.0, 8.0}, o);
  const auto path = scratch_dir() / "user.csv";
  write_packing_csv(path, packing);
  Config config;
  config.sample.from = path.string();
  const Sample s = prepare_sample(config);
  EXPECT_EQ(s.particles.size(), packing.size());  // no cut
  EXPECT_EQ(s.target_packing_fraction, 0.0);
  EXPECT_EQ(s.bond_cutoff, config.sample.bond_cutoff);
  EXPECT_GT(s.bonds.size(), packing.size());
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Vec3& r = s.particles.position[i];
    const double a = 0.5 * s.particles.diameter[i];
    // Entirely inside the inferred cylinder (up to the rounding of the shift).
    EXPECT_LE(std::hypot(r.x, r.y) + a, s.cylinder.radius + 1e-12);
    EXPECT_GE(r.z - a, -1e-12);
    EXPECT_LE(r.z + a, s.cylinder.height + 1e-12);
  }
  // The packing lay between walls 8 D apart, with beads against both.
  EXPECT_LE(s.cylinder.height, 8.0 + 1e-12);
  EXPECT_GT(s.cylinder.height, 7.9);
}

}  // namespace
}  // namespace cgdem
