#include "cgdem/io/checkpoint.hpp"

#include <cstring>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"

namespace cgdem {

namespace {

constexpr char kMagic[8] = {'C', 'G', 'D', 'E', 'M', 'C', 'K', '1'};

struct Writer {
  std::string out;
  template <class T>
  void put(const T& v) {
    const auto* b = reinterpret_cast<const char*>(&v);
    out.append(b, sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};

struct Reader {
  const std::string& data;
  std::size_t pos = 0;
  std::string name;
  template <class T>
  T get() {
    if (pos + sizeof(T) > data.size()) throw InputError(name + ": truncated checkpoint");
    T v;
    std::memcpy(&v, data.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class T>
  void get_vector(std::vector<T>& v, std::size_t expected) {
    const auto n = get<std::uint64_t>();
    if (n != expected) throw InputError(name + ": checkpoint does not match the sample");
    if (pos + n * sizeof(T) > data.size()) throw InputError(name + ": truncated checkpoint");
    v.resize(n);
    std::memcpy(v.data(), data.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
};

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const Simulation& sim,
                      const DriverState& d) {
  Writer w;
  w.out.append(kMagic, 8);
  const Particles& p = sim.particles();
  w.put(sim.step_count());
  w.put(sim.time());
  w.put_vector(p.position);
  w.put_vector(p.velocity);
  w.put_vector(p.omega);
  w.put_vector(p.force);
  w.put_vector(p.torque);
  w.put(static_cast<std::uint64_t>(sim.bonds().size()));
  for (const auto& b : sim.bonds()) {
    w.put(b.s_b);
    w.put(static_cast<std::uint8_t>(b.intact));
  }
  w.put_vector(sim.contact_history());
  w.put(d);
  write_file_atomic(path, w.out);
}

DriverState read_checkpoint(const std::filesystem::path& path, Simulation& sim) {
  const std::string data = read_file(path);
  Reader r{data, 0, path.string()};
  if (data.size() < 8 || std::memcmp(data.data(), kMagic, 8) != 0) {
    throw InputError(path.string() + ": not a cgdem checkpoint");
  }
  r.pos = 8;
  const auto step = r.get<std::uint64_t>();
  const auto time = r.get<double>();
  Particles& p = sim.particles();
  r.get_vector(p.position, p.size());
  r.get_vector(p.velocity, p.size());
  r.get_vector(p.omega, p.size());
  r.get_vector(p.force, p.size());
  r.get_vector(p.torque, p.size());
  if (r.get<std::uint64_t>() != sim.bonds().size()) {
    throw InputError(path.string() + ": checkpoint does not match the sample's bonds");
  }
  for (auto& b : sim.bonds()) {
    b.s_b = r.get<Vec3>();
    b.intact = r.get<std::uint8_t>() != 0;
  }
  const auto n_hist = r.get<std::uint64_t>();
  r.pos -= sizeof(std::uint64_t);
  std::vector<Simulation::ContactHistory> history;
  r.get_vector(history, n_hist);
  const auto d = r.get<DriverState>();
  sim.restore(step, time, history);
  return d;
}

}  // namespace cgdem
