"""Snapshots open in the field's readers: VTK's XML files through meshio (and
VTK itself where installed), the .pvd series, and the OVITO/LAMMPS exports."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import cgdem

meshio = pytest.importorskip("meshio")


def index(run_dir):
    return np.genfromtxt(run_dir / "snapshots" / "index.csv", names=True, delimiter=",",
                         dtype=None, encoding=None)


def test_particles_are_vertex_cells_with_their_state(run_dir):
    snap = np.load(run_dir / "snapshots" / "snap_0002.npy")
    m = meshio.read(run_dir / "snapshots" / "snap_0002.vtu")
    n = json.loads((run_dir / "summary.json").read_text())["n_particles"]
    assert m.points.shape == (n, 3)
    assert [(c.type, len(c.data)) for c in m.cells] == [("vertex", n)]
    for key in ("id", "diameter", "displacement", "velocity", "angular_velocity", "force",
                "torque", "bonds", "family"):
        assert key in m.point_data, key
    np.testing.assert_array_equal(m.point_data["id"], snap["id"])
    np.testing.assert_allclose(m.points[:, 2], snap["z"])
    np.testing.assert_allclose(m.point_data["displacement"][:, 0], snap["x"] - snap["x0"])
    np.testing.assert_array_equal(m.point_data["bonds"], snap["bonds"])


def test_bonds_are_lines_below_the_breaking_threshold(run_dir):
    snap = np.load(run_dir / "snapshots" / "snap_0002.npy")
    b = meshio.read(run_dir / "snapshots" / "snap_0002_bonds.vtu")
    (cells,) = b.cells
    assert cells.type == "line"
    assert len(cells.data) == snap["bonds"].sum() // 2  # every intact bond once
    frac = b.cell_data["energy_fraction"][0]
    assert frac.min() >= 0.0 and frac.max() < 1.0  # an intact bond is below its threshold
    # The stretch is the gap between the two surfaces minus the rest gap.
    i, j = cells.data[:, 0], cells.data[:, 1]
    gap = np.linalg.norm(b.points[j] - b.points[i], axis=1) - 0.5 * (
        snap["diameter"][i] + snap["diameter"][j])
    np.testing.assert_allclose(b.cell_data["stretch"][0], gap - b.cell_data["rest_gap"][0],
                               atol=1e-12)


def test_breaks_so_far_and_the_pvd_series(run_dir):
    idx = index(run_dir)
    breaks = np.genfromtxt(run_dir / "breaks.csv", names=True, delimiter=",")
    for k, step in enumerate(np.atleast_1d(idx["step"])):
        f = run_dir / "snapshots" / f"snap_{k:04d}_breaks.vtu"
        expected = int((np.atleast_1d(breaks["step"]) <= step).sum())
        piece = ET.parse(f).getroot().find("UnstructuredGrid/Piece")
        assert int(piece.get("NumberOfPoints")) == expected
        if expected:  # meshio cannot read a grid without points; VTK and ParaView can
            m = meshio.read(f)
            assert len(m.points) == expected
            assert m.point_data["strain"].max() <= idx["strain"][k] + 1e-9
    for name in ("particles", "bonds", "breaks"):
        root = ET.parse(run_dir / "snapshots" / f"{name}.pvd").getroot()
        times = [float(d.get("timestep")) for d in root.iter("DataSet")]
        np.testing.assert_allclose(times, idx["strain"], rtol=1e-9)
        for d in root.iter("DataSet"):
            assert (run_dir / "snapshots" / d.get("file")).exists()


def test_vtk_reads_the_bonds(run_dir):
    vtk = pytest.importorskip("vtk")
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(run_dir / "snapshots" / "snap_0001_bonds.vtu"))
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfCells() == len(meshio.read(run_dir / "snapshots" / "snap_0001_bonds.vtu").cells[0].data)
    assert g.GetCellData().GetArray("stretch") is not None


def test_exports_for_ovito_and_lammps(run_dir, tmp_path):
    idx = index(run_dir)
    n = json.loads((run_dir / "summary.json").read_text())["n_particles"]
    cgdem("export", str(run_dir), "--format", "xyz", "--out", str(tmp_path / "a.xyz"))
    lines = (tmp_path / "a.xyz").read_text().splitlines()
    assert len(lines) == len(idx) * (n + 2)
    assert lines[0] == str(n) and "Properties=id:I:1:type:I:1:pos:R:3:radius:R:1" in lines[1]
    cgdem("export", str(run_dir), "--format", "lammps-dump", "--out", str(tmp_path / "a.dump"))
    text = (tmp_path / "a.dump").read_text()
    assert text.count("ITEM: TIMESTEP") == len(idx)
    cgdem("export", str(run_dir), "--format", "lammps-data", "--strain", "0.005", "--out",
          str(tmp_path / "a.data"))
    data = (tmp_path / "a.data").read_text()
    assert f"\n{n} atoms\n" in data
    atoms = data.split("Atoms # sphere\n\n")[1].strip().splitlines()
    assert len(atoms) == n
    snap = np.load(run_dir / "snapshots" / "snap_0001.npy")
    first = atoms[0].split()
    assert int(first[0]) == snap["id"][0] + 1
    assert float(first[4]) == pytest.approx(snap["x"][0], abs=1e-12)
    # A data file holds one snapshot.
    r = cgdem("export", str(run_dir), "--format", "lammps-data", "--out", str(tmp_path / "b"),
              check=False)
    assert r.returncode == 2 and "--strain" in r.stderr
