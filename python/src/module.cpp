// The compiled part of the Python package `cgdem` (pybind11): configuration,
// samples, the simulation and a whole run, over the same library as the
// command line. Nothing here computes physics or analyses of its own.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/run.hpp"
#include "cgdem/sim/simulation.hpp"
#include "cgdem/version.hpp"

namespace py = pybind11;
using namespace cgdem;

namespace {

/// A configuration as the command line builds it: a TOML text (or a file)
/// and `--set` overrides, parsed and validated again on every change.
struct ConfigHandle {
  std::string text;    ///< the TOML text ("" for the defaults)
  std::string origin;  ///< file name for messages
  std::vector<std::string> sets;
  Config config;

  void parse() {
    config = parse_config(text, origin, sets);
    validate(config);
  }
  /// A key's resolved value, as JSON (numbers in scaled units, or strings).
  [[nodiscard]] py::object get(const std::string& key) const {
    const auto j = nlohmann::json::parse(resolved_json(config));
    const auto dot = key.find('.');
    if (dot == std::string::npos || !j.contains(key.substr(0, dot)) ||
        !j[key.substr(0, dot)].contains(key.substr(dot + 1))) {
      throw ConfigError(key + ": unknown key");
    }
    const auto& v = j[key.substr(0, dot)][key.substr(dot + 1)];
    return py::module_::import("json").attr("loads")(v.dump());
  }
  void set(const std::string& key, const py::object& value) {
    const std::string text_value = py::isinstance<py::str>(value)
                                       ? "\"" + value.cast<std::string>() + "\""
                                       : py::str(value).cast<std::string>();
    const std::string lowered =
        py::isinstance<py::bool_>(value) ? (value.cast<bool>() ? "true" : "false") : text_value;
    std::vector<std::string> next = sets;
    next.push_back(key + "=" + lowered);
    Config c = parse_config(text, origin, next);  // throws before anything changes
    validate(c);
    sets = std::move(next);
    config = std::move(c);
  }
};

ConfigHandle load(const py::object& path, const std::vector<std::string>& sets) {
  ConfigHandle c;
  c.sets = sets;
  c.origin = "defaults";
  if (!path.is_none()) {
    const std::filesystem::path p = path.cast<std::filesystem::path>();
    c.config = load_config(p, sets);  // the file checks of the command line
    c.text = read_file(p);
    c.origin = p.string();
  }
  c.parse();
  return c;
}

/// A read-only (n, 3) view of Vec3 data owned by `owner`.
py::array_t<double> vec3_view(const std::vector<Vec3>& v, const py::object& owner) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  py::array_t<double> a(
      {static_cast<py::ssize_t>(v.size()), py::ssize_t{3}},
      {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))},
      reinterpret_cast<const double*>(v.data()), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
py::array_t<T> view(const std::vector<T>& v, const py::object& owner) {
  py::array_t<T> a({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))},
                   v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// The bonds of a list as a dict of arrays (indices into the particle arrays).
py::dict bond_arrays(const Bonds& bonds, const Particles& p, bool intact_only) {
  std::vector<std::uint32_t> i, j;
  std::vector<double> gap;
  for (const Bond& b : bonds) {
    if (intact_only && !b.intact) continue;
    i.push_back(p.id[b.i]);
    j.push_back(p.id[b.j]);
    gap.push_back(b.rest_gap);
  }
  py::dict d;
  d["i"] = py::array_t<std::uint32_t>(static_cast<py::ssize_t>(i.size()), i.data());
  d["j"] = py::array_t<std::uint32_t>(static_cast<py::ssize_t>(j.size()), j.data());
  d["rest_gap"] = py::array_t<double>(static_cast<py::ssize_t>(gap.size()), gap.data());
  return d;
}

py::dict stats_dict(const Sample& s) {
  const SampleStats st = sample_stats(s);
  py::dict d;
  d["n_particles"] = st.n_particles;
  d["packing_fraction"] = st.packing_fraction;
  d["n_bonds"] = st.n_bonds;
  d["mean_bonds_per_particle"] = st.mean_bonds_per_particle;
  d["std_bonds_per_particle"] = st.std_bonds_per_particle;
  d["bonds_in_contact_fraction"] = st.bonds_in_contact_fraction;
  d["contacts_per_particle"] = st.contacts_per_particle;
  d["median_rest_gap"] = st.median_rest_gap;
  d["bond_cutoff"] = s.bond_cutoff;
  d["radius"] = s.cylinder.radius;
  d["height"] = s.cylinder.height;
  return d;
}

/// A simulation and the breaks it has made so far.
struct PySimulation {
  PySimulation(const Sample& s, const ConfigHandle& c) : config(c.config), sim(s, c.config) {}
  Config config;
  Simulation sim;
  std::vector<BreakEvent> breaks;
  void collect() {
    for (auto& e : sim.take_breaks()) breaks.push_back(e);
  }
};

py::dict observables(const Observables& o, const Config& c) {
  py::dict d;
  d["step"] = o.step;
  d["time"] = o.time;
  d["strain"] = o.strain;
  d["stress"] = o.stress;
  d["stress_mpa"] = c.units.to_si(o.stress, Dimension::stress) / 1e6;
  d["intact_bonds"] = o.intact_bonds;
  d["broken_bonds"] = o.broken_bonds;
  d["mean_z"] = o.mean_z;
  d["contacts"] = o.contacts;
  d["kinetic_energy"] = o.kinetic_energy;
  d["elastic_energy"] = o.elastic_energy;
  return d;
}

/// A run's summary as summary.json states it, as a Python dict.
py::object summary_dict(const RunSummary& s, const Config& c) {
  return py::module_::import("json").attr("loads")(summary_json(s, c).dump());
}

}  // namespace

PYBIND11_MODULE(_cgdem, m) {
  m.doc() = "cgdem's engine: configuration, samples, the simulation, whole runs";
  m.attr("__version__") = kVersion;
  // Exceptions: the command line's exit status 2 is a ValueError, 1 a RuntimeError.
  static py::exception<ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<SimulationError> simulation_error(m, "SimulationError", PyExc_RuntimeError);
  static py::exception<OutputError> output_error(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      config_error(e.what());
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const SimulationError& e) {
      simulation_error(e.what());
    } catch (const OutputError& e) {
      output_error(e.what());
    }
  });

  py::class_<ConfigHandle>(m, "Config",
                           R"(A configuration, validated as the command line validates it.

Keys are "section.name" (`cgdem config --defaults` lists them). Values with
units are strings ("2.11 mm"); bare numbers are scaled units (D = 1).)")
      .def(py::init([](const std::vector<std::string>& sets) { return load(py::none(), sets); }),
           py::arg("sets") = std::vector<std::string>{},
           "The defaults, with `sets` overrides ('key=value', as --set).")
      .def_static("load", &load, py::arg("path"), py::arg("sets") = std::vector<std::string>{},
                  "Loads a TOML file with `sets` overrides, as `cgdem run FILE --set ...`.")
      .def("get", &ConfigHandle::get, py::arg("key"),
           "The resolved value of a key (numbers in scaled units).")
      .def("set", &ConfigHandle::set, py::arg("key"), py::arg("value"),
           "Sets a key as --set does; raises ConfigError naming it, leaving the config unchanged.")
      .def("__getitem__", &ConfigHandle::get)
      .def("__setitem__", &ConfigHandle::set)
      .def(
          "toml", [](const ConfigHandle& c) { return resolved_toml(c.config); },
          "The resolved configuration as TOML (config.toml of a run).")
      .def_property_readonly("overrides", [](const ConfigHandle& c) { return c.sets; });

  py::class_<Sample>(m, "Sample", "A bonded cylindrical sample (particles, bonds, cylinder).")
      .def_property_readonly(
          "positions",
          [](py::object self) {
            return vec3_view(self.cast<const Sample&>().particles.position, self);
          },
          "(N, 3) bead centres (read-only view).")
      .def_property_readonly(
          "diameters",
          [](py::object self) { return view(self.cast<const Sample&>().particles.diameter, self); })
      .def_property_readonly(
          "ids",
          [](py::object self) { return view(self.cast<const Sample&>().particles.id, self); })
      .def_property_readonly(
          "bonds", [](const Sample& s) { return bond_arrays(s.bonds, s.particles, false); },
          "Dict of arrays i, j (particle ids) and rest_gap (D).")
      .def_property_readonly("stats", &stats_dict,
                             "N, phi, Z, contacts, rest gaps (as sample.json).")
      .def(
          "write",
          [](const Sample& s, const std::filesystem::path& dir, const ConfigHandle& c) {
            write_sample(dir, s, c.config);
          },
          py::arg("dir"), py::arg("config"),
          "Writes the sample directory (as `cgdem pack --out`).");

  m.def(
      "pack", [](const ConfigHandle& c) { return prepare_sample(c.config); }, py::arg("config"),
      "Prepares the sample of `config` (as `cgdem pack`).");
  m.def(
      "read_sample",
      [](const std::filesystem::path& dir, const ConfigHandle& c) {
        return read_sample(dir, c.config.material, c.config.bond);
      },
      py::arg("dir"), py::arg("config"), "Reads a sample directory, every check included.");

  py::class_<PySimulation>(m, "Simulation", R"(A compression test in memory.

Arrays are read-only views of the engine's state, in its internal particle
order (`ids` maps it to the sample's ids); they stay valid while the
simulation lives and change as it advances.)")
      .def(py::init<const Sample&, const ConfigHandle&>(), py::arg("sample"), py::arg("config"))
      .def(
          "step",
          [](PySimulation& s, std::uint64_t n) {
            py::gil_scoped_release release;
            s.sim.advance(n);
            s.collect();
          },
          py::arg("n") = 1, "Advances n steps.")
      .def(
          "advance_to",
          [](PySimulation& s, double strain) {
            const double t = s.sim.loading().time_at_strain(strain);
            const auto target = static_cast<std::uint64_t>(std::ceil(t / s.sim.dt() - 1e-9));
            py::gil_scoped_release release;
            if (target > s.sim.step_count()) s.sim.advance(target - s.sim.step_count());
            s.collect();
          },
          py::arg("strain"), "Advances to the first step at or beyond `strain`.")
      .def(
          "observe", [](const PySimulation& s) { return observables(s.sim.observe(), s.config); },
          "Stress, counts and energies now (a row of series.csv).")
      .def("check_health", [](const PySimulation& s) { s.sim.check_health(); })
      .def_property_readonly("strain", [](const PySimulation& s) { return s.sim.strain(); })
      .def_property_readonly("time", [](const PySimulation& s) { return s.sim.time(); })
      .def_property_readonly("step_count", [](const PySimulation& s) { return s.sim.step_count(); })
      .def_property_readonly("dt", [](const PySimulation& s) { return s.sim.dt(); })
      .def_property_readonly(
          "stress", [](const PySimulation& s) { return s.sim.stress(); },
          "Compressive stress (scaled).")
      .def_property_readonly("ids",
                             [](py::object self) {
                               return view(self.cast<const PySimulation&>().sim.particles().id,
                                           self);
                             })
      .def_property_readonly("positions",
                             [](py::object self) {
                               return vec3_view(
                                   self.cast<const PySimulation&>().sim.particles().position, self);
                             })
      .def_property_readonly("velocities",
                             [](py::object self) {
                               return vec3_view(
                                   self.cast<const PySimulation&>().sim.particles().velocity, self);
                             })
      .def_property_readonly("angular_velocities",
                             [](py::object self) {
                               return vec3_view(
                                   self.cast<const PySimulation&>().sim.particles().omega, self);
                             })
      .def_property_readonly("forces",
                             [](py::object self) {
                               return vec3_view(
                                   self.cast<const PySimulation&>().sim.particles().force, self);
                             })
      .def_property_readonly("diameters",
                             [](py::object self) {
                               return view(
                                   self.cast<const PySimulation&>().sim.particles().diameter, self);
                             })
      .def_property_readonly(
          "bonds",
          [](const PySimulation& s) { return bond_arrays(s.sim.bonds(), s.sim.particles(), true); },
          "The intact bonds: dict of arrays i, j (ids) and rest_gap.")
      .def_property_readonly(
          "breaks",
          [](const PySimulation& s) {
            const auto n = static_cast<py::ssize_t>(s.breaks.size());
            py::array_t<double> strain(n), x(std::vector<py::ssize_t>{n, 3}), en(n), et(n);
            py::array_t<std::uint32_t> i(n), j(n);
            for (py::ssize_t k = 0; k < n; ++k) {
              const BreakEvent& e = s.breaks[static_cast<std::size_t>(k)];
              strain.mutable_at(k) = e.strain;
              i.mutable_at(k) = e.id_i;
              j.mutable_at(k) = e.id_j;
              x.mutable_at(k, 0) = e.midpoint.x;
              x.mutable_at(k, 1) = e.midpoint.y;
              x.mutable_at(k, 2) = e.midpoint.z;
              en.mutable_at(k) = e.normal_energy;
              et.mutable_at(k) = e.tangential_energy;
            }
            py::dict d;
            d["strain"] = strain;
            d["id_i"] = i;
            d["id_j"] = j;
            d["midpoint"] = x;
            d["normal_energy"] = en;
            d["tangential_energy"] = et;
            return d;
          },
          "The breaks so far (as breaks.csv).");

  m.def(
      "run",
      [](const ConfigHandle& c, const std::filesystem::path& out, const Sample* sample,
         bool overwrite) {
        RunOptions o;
        o.dir = out;
        o.replace = overwrite;
        RunSummary s;
        {
          const Sample made = sample ? Sample{} : prepare_sample(c.config);
          py::gil_scoped_release release;
          s = run_compression(c.config, sample ? *sample : made, o);
        }
        return summary_dict(s, c.config);
      },
      py::arg("config"), py::arg("out"), py::arg("sample") = nullptr, py::arg("overwrite") = false,
      "Runs the compression test into a run directory, as `cgdem run --out` (same files).");
  m.def(
      "resume",
      [](const std::filesystem::path& dir) {
        RunOptions o;
        o.dir = dir;
        RunSummary s;
        {
          py::gil_scoped_release release;
          s = resume_compression(o);
        }
        return summary_dict(s, load_config(dir / "config.toml"));
      },
      py::arg("dir"), "Continues a run from its checkpoint, as `cgdem run --resume`.");
}
