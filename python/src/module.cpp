// The compiled part of the Python package `cgdem` (pybind11): configuration,
// samples, the simulation and a whole run, over the same library as the
// command line. Nothing here computes physics or analyses of its own.

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/config.hpp"
#include "cgdem/io/dir_lock.hpp"
#include "cgdem/io/json_text.hpp"
#include "cgdem/io/sample_io.hpp"
#include "cgdem/prepare/prepare_sample.hpp"
#include "cgdem/sim/run.hpp"
#include "cgdem/sim/simulation.hpp"
#include "cgdem/sim/timestep.hpp"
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
    return py::module_::import("json").attr("loads")(json_text(v, -1));
  }
  void set(const std::string& key, const py::object& value) {
    // Only a schema key: "k=v" spliced into --set would set another value.
    const std::vector<std::string> keys = config_keys();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      throw ConfigError(key + ": unknown key");
    }
    // A JSON string is a TOML basic string: quotes and backslashes escaped.
    const std::string text_value = py::isinstance<py::str>(value)
                                       ? nlohmann::json(value.cast<std::string>()).dump()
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
  // step() runs without the GIL: a second Python thread waits here (see Busy).
  mutable std::mutex mutex;
  std::string failure;  // why a step failed its health check; then it steps no more

  void collect() {
    for (auto& e : sim.take_breaks()) breaks.push_back(e);
  }
  // Particle-steps of one chunk of a long call (about 0.1 s): between chunks,
  // Ctrl-C raises KeyboardInterrupt and the health checks of `cgdem run` apply.
  static constexpr double kChunkParticleSteps = 2e6;
  void advance(std::uint64_t n) {
    if (!failure.empty()) throw SimulationError("the simulation failed earlier: " + failure);
    const double per =
        kChunkParticleSteps / static_cast<double>(std::max<std::size_t>(1, sim.particles().size()));
    const auto chunk = static_cast<std::uint64_t>(std::clamp(per, 1.0, 1e5));
    while (n > 0) {
      const std::uint64_t k = std::min(n, chunk);
      {
        py::gil_scoped_release release;
        sim.advance(k);
        collect();
      }
      n -= k;
      try {
        sim.check_health();
      } catch (const SimulationError& e) {
        failure = e.what();
        throw;
      }
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }
};

/// Holds a simulation for one call. It is taken with the GIL released, so
/// that a thread holding it can take the GIL between chunks: no deadlock.
class Busy {
 public:
  explicit Busy(const PySimulation& s) : lock_(s.mutex, std::defer_lock) {
    if (!lock_.try_lock()) {
      py::gil_scoped_release release;
      lock_.lock();
    }
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

/// The simulation behind `self`, held for the call; a TypeError, not a crash,
/// for an object that was never initialised (Simulation.__new__(Simulation)).
template <class T>
T& initialised(const py::object& self) {
  auto* inst = reinterpret_cast<py::detail::instance*>(self.ptr());
  const auto vh = inst->get_value_and_holder(py::detail::get_type_info(typeid(T)));
  if (!vh || !vh.holder_constructed() || vh.value_ptr() == nullptr) {
    throw py::type_error(std::string(py::str(py::type::of(self).attr("__name__"))) +
                         " object is not initialised (call its constructor)");
  }
  return *vh.template value_ptr<T>();
}

/// An argument `name` that must be an initialised `cls` (a TypeError otherwise).
template <class T>
const T& argument(const py::object& o, const char* name, const char* cls) {
  if (!py::isinstance<T>(o)) {
    throw py::type_error(fmt::format("{} must be a cgdem.{}, got {}", name, cls,
                                     std::string(py::str(py::type::of(o).attr("__name__")))));
  }
  return initialised<T>(o);
}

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
  return py::module_::import("json").attr("loads")(json_text(summary_json(s, c), -1));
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
      .def(
          "get",
          [](const py::object& self, const std::string& key) {
            return initialised<ConfigHandle>(self).get(key);
          },
          py::arg("key"), "The resolved value of a key (numbers in scaled units).")
      .def(
          "set",
          [](const py::object& self, const std::string& key, const py::object& value) {
            initialised<ConfigHandle>(self).set(key, value);
          },
          py::arg("key"), py::arg("value"),
          "Sets a key as --set does; raises ConfigError naming it, leaving the config unchanged.")
      .def("__getitem__",
           [](const py::object& self, const std::string& key) {
             return initialised<ConfigHandle>(self).get(key);
           })
      .def("__setitem__",
           [](const py::object& self, const std::string& key, const py::object& value) {
             initialised<ConfigHandle>(self).set(key, value);
           })
      .def(
          "toml",
          [](const py::object& self) {
            return resolved_toml(initialised<ConfigHandle>(self).config);
          },
          "The resolved configuration as TOML (config.toml of a run).")
      .def_property_readonly(
          "overrides", [](const py::object& self) { return initialised<ConfigHandle>(self).sets; });

  py::class_<Sample>(m, "Sample", "A bonded cylindrical sample (particles, bonds, cylinder).")
      .def_property_readonly(
          "positions",
          [](const py::object& self) {
            return vec3_view(initialised<Sample>(self).particles.position, self);
          },
          "(N, 3) bead centres (read-only view).")
      .def_property_readonly("diameters",
                             [](const py::object& self) {
                               return view(initialised<Sample>(self).particles.diameter, self);
                             })
      .def_property_readonly(
          "ids",
          [](const py::object& self) { return view(initialised<Sample>(self).particles.id, self); })
      .def_property_readonly(
          "bonds",
          [](const py::object& self) {
            const Sample& s = initialised<Sample>(self);
            return bond_arrays(s.bonds, s.particles, false);
          },
          "Dict of arrays i, j (particle ids) and rest_gap (D).")
      .def_property_readonly(
          "stats", [](const py::object& self) { return stats_dict(initialised<Sample>(self)); },
          "N, phi, Z, contacts, rest gaps (as sample.json).")
      .def(
          "write",
          [](const py::object& self, const std::filesystem::path& dir, const py::object& config,
             bool overwrite) {
            const Sample& s = initialised<Sample>(self);
            const ConfigHandle& c = argument<ConfigHandle>(config, "config", "Config");
            // An empty name put the lock file into the working directory.
            if (dir.empty()) throw InputError("Sample.write: dir must name a directory, got ''");
            // The rules of `cgdem pack --out`: never into a run, nor over a sample unasked.
            const DirectoryLock lock(dir, "pack");
            std::error_code ec;
            for (const char* f : {"summary.json", "checkpoint.bin", "config.toml"}) {
              if (std::filesystem::exists(dir / f, ec)) {
                throw InputError(fmt::format(
                    "{}: the directory holds a run ({} exists); a sample goes into a directory "
                    "of its own",
                    dir.string(), f));
              }
            }
            if (!overwrite && std::filesystem::exists(dir / "sample.json", ec)) {
              throw InputError(fmt::format(
                  "{}: the directory already holds a sample; pass overwrite=True to replace it",
                  dir.string()));
            }
            write_sample(dir, s, c.config);
          },
          py::arg("dir"), py::arg("config"), py::arg("overwrite") = false,
          "Writes the sample directory (as `cgdem pack --out`; an existing sample is replaced "
          "only with overwrite=True).");

  m.def(
      "pack",
      [](const py::object& c) {
        return prepare_sample(argument<ConfigHandle>(c, "config", "Config").config);
      },
      py::arg("config"), "Prepares the sample of `config` (as `cgdem pack`).");
  m.def(
      "read_sample",
      [](const std::filesystem::path& dir, const py::object& config) {
        const ConfigHandle& c = argument<ConfigHandle>(config, "config", "Config");
        return read_sample(dir, c.config.material, c.config.bond);
      },
      py::arg("dir"), py::arg("config"), "Reads a sample directory, every check included.");

  py::class_<PySimulation>(m, "Simulation", R"(A compression test in memory.

Arrays are read-only views of the engine's state, in its internal particle
order (`ids` maps it to the sample's ids); they stay valid while the
simulation lives and change as it advances. One thread uses it at a time: a
call from another thread waits for the one in progress.)")
      .def(py::init([](const py::object& sample, const py::object& config) {
             return std::make_unique<PySimulation>(
                 argument<Sample>(sample, "sample", "Sample"),
                 argument<ConfigHandle>(config, "config", "Config"));
           }),
           py::arg("sample"), py::arg("config"))
      .def(
          "step",
          [](const py::object& self, std::uint64_t n) {
            PySimulation& s = initialised<PySimulation>(self);
            const Busy busy(s);
            if (static_cast<double>(n) > kMaxRunSteps) {
              throw ConfigError(fmt::format(
                  "step: n = {} is more than the {:g} steps a run may take", n, kMaxRunSteps));
            }
            s.advance(n);
          },
          py::arg("n") = 1, "Advances n steps (Ctrl-C raises KeyboardInterrupt between chunks).")
      .def(
          "advance_to",
          [](const py::object& self, double strain) {
            PySimulation& s = initialised<PySimulation>(self);
            const Busy busy(s);
            if (!std::isfinite(strain) || strain < 0.0) {
              throw ConfigError(fmt::format(
                  "advance_to: strain = {} must be a finite, non-negative number", strain));
            }
            const double steps = s.sim.loading().time_at_strain(strain) / s.sim.dt() - 1e-9;
            const auto now = static_cast<double>(s.sim.step_count());
            if (steps < now - 1.0) {
              throw ConfigError(fmt::format(
                  "advance_to: strain = {} lies behind the current strain {} (a simulation only "
                  "goes forward)",
                  strain, s.sim.strain()));
            }
            if (steps - now > kMaxRunSteps) {
              throw ConfigError(fmt::format(
                  "advance_to: strain = {} needs {:.3g} steps, more than the {:g} a run may take",
                  strain, steps - now, kMaxRunSteps));
            }
            const auto target = static_cast<std::uint64_t>(std::max(0.0, std::ceil(steps)));
            if (target > s.sim.step_count()) s.advance(target - s.sim.step_count());
          },
          py::arg("strain"),
          "Advances to the first step at or beyond `strain` (Ctrl-C raises KeyboardInterrupt).")
      .def(
          "observe",
          [](const py::object& self) {
            const PySimulation& s = initialised<PySimulation>(self);
            const Busy busy(s);
            return observables(s.sim.observe(), s.config);
          },
          "Stress, counts and energies now (a row of series.csv).")
      .def("check_health",
           [](const py::object& self) {
             const PySimulation& s = initialised<PySimulation>(self);
             const Busy busy(s);
             if (!s.failure.empty()) throw SimulationError(s.failure);
             s.sim.check_health();
           })
      .def_property_readonly("strain",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return s.sim.strain();
                             })
      .def_property_readonly("time",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return s.sim.time();
                             })
      .def_property_readonly("step_count",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return s.sim.step_count();
                             })
      .def_property_readonly(
          "dt", [](const py::object& self) { return initialised<PySimulation>(self).sim.dt(); })
      .def_property_readonly(
          "threads",
          [](const py::object& self) { return initialised<PySimulation>(self).sim.threads(); },
          "The threads a step is split over (run.threads, 0: all cores).")
      .def_property_readonly(
          "stress",
          [](const py::object& self) {
            const PySimulation& s = initialised<PySimulation>(self);
            const Busy busy(s);
            return s.sim.stress();
          },
          "Compressive stress (scaled).")
      .def_property_readonly("ids",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return view(s.sim.particles().id, self);
                             })
      .def_property_readonly("positions",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return vec3_view(s.sim.particles().position, self);
                             })
      .def_property_readonly("velocities",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return vec3_view(s.sim.particles().velocity, self);
                             })
      .def_property_readonly("angular_velocities",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return vec3_view(s.sim.particles().omega, self);
                             })
      .def_property_readonly("forces",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return vec3_view(s.sim.particles().force, self);
                             })
      .def_property_readonly("diameters",
                             [](const py::object& self) {
                               const PySimulation& s = initialised<PySimulation>(self);
                               const Busy busy(s);
                               return view(s.sim.particles().diameter, self);
                             })
      .def_property_readonly(
          "bonds",
          [](const py::object& self) {
            const PySimulation& s = initialised<PySimulation>(self);
            const Busy busy(s);
            return bond_arrays(s.sim.bonds(), s.sim.particles(), true);
          },
          "The intact bonds: dict of arrays i, j (ids) and rest_gap.")
      .def_property_readonly(
          "breaks",
          [](const py::object& self) {
            const PySimulation& s = initialised<PySimulation>(self);
            const Busy busy(s);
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
      [](const py::object& config, const std::filesystem::path& out, const py::object& given,
         bool overwrite) {
        const ConfigHandle& c = argument<ConfigHandle>(config, "config", "Config");
        const Sample* sample =
            given.is_none() ? nullptr : &argument<Sample>(given, "sample", "Sample");
        // An empty path would put the run's files into the working directory.
        if (out.empty()) throw InputError("run: out must name a run directory, got ''");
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
      py::arg("config"), py::arg("out"), py::arg("sample") = py::none(),
      py::arg("overwrite") = false,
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
