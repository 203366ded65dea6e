#include "cgdem/io/snapshot_io.hpp"

#include <charconv>
#include <fmt/format.h>

#include <cstring>
#include <string>

#include "cgdem/core/error.hpp"
#include "cgdem/io/atomic_file.hpp"

namespace cgdem {

namespace {

constexpr const char* kDescr =
    "[('id', '<u4'), ('x0', '<f8'), ('y0', '<f8'), ('z0', '<f8'), ('x', '<f8'), ('y', '<f8'), "
    "('z', '<f8'), ('diameter', '<f8'), ('bonds', '<i4'), ('family', 'u1')]";
constexpr std::size_t kRecord = 4 + 7 * 8 + 4 + 1;

template <class T>
void put(std::string& out, const T& v) {
  char buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));
  out.append(buf, sizeof(T));
}

template <class T>
T get(const char*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

}  // namespace

Snapshot make_snapshot(const Particles& p, const std::vector<int>& z, std::uint64_t step,
                       double strain) {
  Snapshot s;
  s.step = step;
  s.strain = strain;
  s.id = p.id;
  s.position0 = p.position0;
  s.position = p.position;
  s.diameter = p.diameter;
  s.bonds.assign(z.begin(), z.end());
  s.family.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) s.family[i] = static_cast<std::uint8_t>(p.family[i]);
  return s;
}

void write_snapshot_npy(const std::filesystem::path& path, const Snapshot& s) {
  // NPY format 1.0: magic, version, little-endian header length, header dict
  // padded with spaces to a multiple of 64 bytes and ending in '\n'.
  std::string header = fmt::format("{{'descr': {}, 'fortran_order': False, 'shape': ({},), }}",
                                   kDescr, s.id.size());
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  put(out, static_cast<std::uint16_t>(header.size()));
  out += header;
  out.reserve(out.size() + kRecord * s.id.size());
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    put(out, s.id[i]);
    put(out, s.position0[i].x);
    put(out, s.position0[i].y);
    put(out, s.position0[i].z);
    put(out, s.position[i].x);
    put(out, s.position[i].y);
    put(out, s.position[i].z);
    put(out, s.diameter[i]);
    put(out, s.bonds[i]);
    put(out, s.family[i]);
  }
  write_file_atomic(path, out);
}

Snapshot read_snapshot_npy(const std::filesystem::path& path) {
  const std::string data = read_file(path);
  if (data.size() < 10 || data.compare(0, 6, "\x93NUMPY") != 0) {
    throw InputError(path.string() + ": not a NumPy file");
  }
  const char* p = data.data() + 8;
  const auto hlen = get<std::uint16_t>(p);
  if (10 + static_cast<std::size_t>(hlen) > data.size()) {
    throw InputError(path.string() + ": truncated (the header is cut)");
  }
  const std::string header(p, hlen);
  p += hlen;
  if (header.find(kDescr) == std::string::npos) {
    throw InputError(path.string() + ": not a cgdem snapshot (unexpected fields)");
  }
  // The shape (n,) of the header must match the records that follow.
  const std::size_t at = header.find("'shape': (");
  std::size_t n = 0;
  const char* digits = at == std::string::npos ? nullptr : header.data() + at + 10;
  if (!digits || std::from_chars(digits, header.data() + header.size(), n).ec != std::errc{}) {
    throw InputError(path.string() + ": the header has no shape");
  }
  const std::size_t body = data.size() - 10 - hlen;
  if (body != n * kRecord) {
    throw InputError(fmt::format("{}: {} bytes of records for a shape of {} particles: the file is "
                                 "truncated or corrupted",
                                 path.string(), body, n));
  }
  Snapshot s;
  s.id.resize(n); s.position0.resize(n); s.position.resize(n); s.diameter.resize(n);
  s.bonds.resize(n); s.family.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.id[i] = get<std::uint32_t>(p);
    s.position0[i] = {get<double>(p), get<double>(p), get<double>(p)};
    s.position[i] = {get<double>(p), get<double>(p), get<double>(p)};
    s.diameter[i] = get<double>(p);
    s.bonds[i] = get<std::int32_t>(p);
    s.family[i] = get<std::uint8_t>(p);
  }
  return s;
}

void write_snapshot_vtu(const std::filesystem::path& path, const Snapshot& s) {
  const std::size_t n = s.id.size();
  std::string out;
  out.reserve(n * 160);
  out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n";
  out += fmt::format("<!-- cgdem snapshot: step {} strain {:.6g}; scaled units (D = 1) -->\n",
                     s.step, s.strain);
  out += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"0\">\n<PointData>\n", n);
  out += "<DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">\n";
  for (auto v : s.id) out += fmt::format("{}\n", v);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"diameter\" format=\"ascii\">\n";
  for (auto v : s.diameter) out += fmt::format("{:.9g}\n", v);
  out += "</DataArray>\n<DataArray type=\"Int32\" Name=\"bonds\" format=\"ascii\">\n";
  for (auto v : s.bonds) out += fmt::format("{}\n", v);
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"family\" format=\"ascii\">\n";
  for (auto v : s.family) out += fmt::format("{}\n", v);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 u = s.position[i] - s.position0[i];
    out += fmt::format("{:.9g} {:.9g} {:.9g}\n", u.x, u.y, u.z);
  }
  out += "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" "
         "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& r : s.position) out += fmt::format("{:.9g} {:.9g} {:.9g}\n", r.x, r.y, r.z);
  out += "</DataArray>\n</Points>\n<Cells>\n"
         "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\"></DataArray>\n"
         "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\"></DataArray>\n"
         "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\"></DataArray>\n"
         "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  write_file_atomic(path, out);
}

}  // namespace cgdem
