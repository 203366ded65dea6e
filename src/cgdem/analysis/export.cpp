#include "cgdem/analysis/export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cgdem/analysis/run_reader.hpp"
#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"

namespace cgdem::analysis {

namespace {

/// A box around the cylinder and every bead of the snapshot (beads freed by
/// the failure may have left the cylinder).
struct Box {
  Vec3 lo, hi;
};

Box box_of(const RunData& run, const Snapshot& s) {
  const double r = run.cylinder.radius + 1.0;
  Box b{{-r, -r, -1.0}, {r, r, run.cylinder.height + 1.0}};
  for (std::size_t i = 0; i < s.position.size(); ++i) {
    const Vec3& x = s.position[i];
    const double h = 0.5 * s.diameter[i] + 0.5;
    b.lo = {std::min(b.lo.x, x.x - h), std::min(b.lo.y, x.y - h), std::min(b.lo.z, x.z - h)};
    b.hi = {std::max(b.hi.x, x.x + h), std::max(b.hi.y, x.y + h), std::max(b.hi.z, x.z + h)};
  }
  return b;
}

int type_of(std::uint8_t family) {
  return static_cast<int>(family) + 1;
}

/// One line per bead: id (+ `id_offset`), type, x y z, radius, bonds, dx dy dz:
/// the columns of the XYZ frame and of the dump.
std::string atom_lines(const Snapshot& s, std::uint32_t id_offset) {
  std::string out;
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    const Vec3& x = s.position[i];
    const Vec3 u = x - s.position0[i];
    out += fmt::format("{} {} {:.10g} {:.10g} {:.10g} {:.10g} {} {:.10g} {:.10g} {:.10g}\n",
                       s.id[i] + id_offset, type_of(s.family[i]), x.x, x.y, x.z,
                       0.5 * s.diameter[i], s.bonds[i], u.x, u.y, u.z);
  }
  return out;
}

std::string xyz_frame(const RunData& run, const Snapshot& s) {
  const Box b = box_of(run, s);
  const Vec3 e = b.hi - b.lo;
  std::string out = fmt::format("{}\n", s.id.size());
  out += fmt::format(
      "Lattice=\"{:.10g} 0 0 0 {:.10g} 0 0 0 {:.10g}\" Origin=\"{:.10g} {:.10g} {:.10g}\" "
      "Properties=id:I:1:type:I:1:pos:R:3:radius:R:1:bonds:I:1:displacement:R:3 "
      "Time={:.10g} step={} strain={:.10g} pbc=\"F F F\"\n",
      e.x, e.y, e.z, b.lo.x, b.lo.y, b.lo.z, s.strain + 0.0, s.step, s.strain + 0.0);
  return out + atom_lines(s, 0);
}

std::string dump_frame(const RunData& run, const Snapshot& s) {
  const Box b = box_of(run, s);
  std::string out =
      fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n", s.step, s.id.size());
  out +=
      fmt::format("ITEM: BOX BOUNDS ff ff ff\n{:.10g} {:.10g}\n{:.10g} {:.10g}\n{:.10g} {:.10g}\n",
                  b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z);
  out += "ITEM: ATOMS id type x y z radius bonds dx dy dz\n";
  return out + atom_lines(s, 1);
}

std::string data_file(const RunData& run, const Snapshot& s) {
  const Box b = box_of(run, s);
  // The scaled mass of a bead of diameter d is d^3: a density of 6/pi.
  const double density = 6.0 / std::numbers::pi;
  std::string out = fmt::format(
      "LAMMPS data file from cgdem: {} at step {} (strain {:.10g}); scaled units (D = 1, mean "
      "bead mass 1); types 1 free, 2 bottom layer, 3 top layer\n\n{} atoms\n3 atom types\n\n",
      run.dir.string(), s.step, s.strain, s.id.size());
  out +=
      fmt::format("{:.10g} {:.10g} xlo xhi\n{:.10g} {:.10g} ylo yhi\n{:.10g} {:.10g} zlo zhi\n\n",
                  b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z);
  out += "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    const Vec3& x = s.position[i];
    out += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", s.id[i] + 1,
                       type_of(s.family[i]), s.diameter[i], density, x.x, x.y, x.z);
  }
  return out;
}

}  // namespace

ExportFormat export_format(const std::string& name) {
  if (name == "xyz") return ExportFormat::xyz;
  if (name == "lammps-dump") return ExportFormat::lammps_dump;
  if (name == "lammps-data") return ExportFormat::lammps_data;
  throw InputError(
      fmt::format("--format {}: one of \"xyz\", \"lammps-dump\", \"lammps-data\"", name));
}

std::vector<SnapshotEntry> export_selection(const RunData& run, double strain) {
  if (run.snapshots.empty()) {
    throw InputError(run.dir.string() + " has no snapshots (output.snapshots)");
  }
  if (strain < 0.0) return run.snapshots;
  // A strain the run never reached would silently pick its last snapshot.
  double reached = run.snapshots.back().strain;
  if (!run.series.empty()) reached = std::max(reached, run.series.back().strain);
  if (!(strain <= reached)) {
    throw InputError(fmt::format(
        "--strain {}: beyond the strain {:.6g} the run reached (its snapshots lie in [{:.6g}, "
        "{:.6g}])",
        strain, reached, run.snapshots.front().strain, run.snapshots.back().strain));
  }
  const auto it =
      std::min_element(run.snapshots.begin(), run.snapshots.end(),
                       [strain](const SnapshotEntry& a, const SnapshotEntry& b) {
                         return std::abs(a.strain - strain) < std::abs(b.strain - strain);
                       });
  return {*it};
}

void write_export(const std::filesystem::path& out, const RunData& run,
                  const std::vector<SnapshotEntry>& snapshots, ExportFormat format) {
  if (format == ExportFormat::lammps_data && snapshots.size() != 1) {
    throw InputError("--format lammps-data writes one snapshot: choose it with --strain");
  }
  std::string text;
  for (const SnapshotEntry& e : snapshots) {
    const Snapshot s = load_snapshot(e);
    text += format == ExportFormat::xyz           ? xyz_frame(run, s)
            : format == ExportFormat::lammps_dump ? dump_frame(run, s)
                                                  : data_file(run, s);
  }
  write_file_atomic(out, text);
}

}  // namespace cgdem::analysis
