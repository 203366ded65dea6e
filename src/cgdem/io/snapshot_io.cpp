#include "cgdem/io/snapshot_io.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cstring>
#include <string>
#include <type_traits>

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
  std::string header =
      fmt::format("{{'descr': {}, 'fortran_order': False, 'shape': ({},), }}", kDescr, s.id.size());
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
    throw InputError(
        fmt::format("{}: {} bytes of records for a shape of {} particles: the file is "
                    "truncated or corrupted",
                    path.string(), body, n));
  }
  Snapshot s;
  s.id.resize(n);
  s.position0.resize(n);
  s.position.resize(n);
  s.diameter.resize(n);
  s.bonds.resize(n);
  s.family.resize(n);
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

namespace {

std::string base64(const std::string& in) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < in.size(); k += 3) {
    const auto a = static_cast<unsigned char>(in[k]), b = static_cast<unsigned char>(in[k + 1]),
               c = static_cast<unsigned char>(in[k + 2]);
    out += kAlphabet[a >> 2];
    out += kAlphabet[((a & 3) << 4) | (b >> 4)];
    out += kAlphabet[((b & 15) << 2) | (c >> 6)];
    out += kAlphabet[c & 63];
  }
  if (k < in.size()) {
    const auto a = static_cast<unsigned char>(in[k]);
    const auto b = k + 1 < in.size() ? static_cast<unsigned char>(in[k + 1]) : 0;
    out += kAlphabet[a >> 2];
    out += kAlphabet[((a & 3) << 4) | (b >> 4)];
    out += k + 1 < in.size() ? kAlphabet[(b & 15) << 2] : '=';
    out += '=';
  }
  return out;
}

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  if constexpr (std::is_same_v<T, std::uint32_t>) return "UInt32";
  if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
}

/// One binary DataArray (base64 of a UInt64 byte count and the raw values).
template <class T>
std::string data_array(std::string_view name, const std::vector<T>& v) {
  std::string raw;
  put(raw, static_cast<std::uint64_t>(v.size() * sizeof(T)));
  for (const T& x : v) put(raw, x);
  return fmt::format("<DataArray type=\"{}\" Name=\"{}\" format=\"binary\">{}</DataArray>\n",
                     vtk_type<T>(), name, base64(raw));
}

std::string data_array(std::string_view name, const std::vector<Vec3>& v) {
  std::string raw;
  put(raw, static_cast<std::uint64_t>(v.size() * 24));
  for (const Vec3& x : v) {
    put(raw, x.x);
    put(raw, x.y);
    put(raw, x.z);
  }
  return fmt::format(
      "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"binary\">{}"
      "</DataArray>\n",
      name, base64(raw));
}

/// A whole .vtu: points, cells of one type (`per_cell` points each) and data.
std::string unstructured_grid(std::string_view comment, const std::vector<Vec3>& points,
                              const std::vector<std::int64_t>& connectivity, int per_cell,
                              std::uint8_t cell_type, const std::string& point_data,
                              const std::string& cell_data) {
  const std::size_t cells = connectivity.size() / static_cast<std::size_t>(per_cell);
  std::vector<std::int64_t> offsets(cells);
  for (std::size_t c = 0; c < cells; ++c)
    offsets[c] = static_cast<std::int64_t>((c + 1) * per_cell);
  const std::vector<std::uint8_t> types(cells, cell_type);
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n";
  out += fmt::format("<!-- {} -->\n", comment);
  out += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points.size(), cells);
  out += "<PointData>\n" + point_data + "</PointData>\n";
  out += "<CellData>\n" + cell_data + "</CellData>\n";
  out += "<Points>\n" + data_array("Points", points) + "</Points>\n";
  out += "<Cells>\n" + data_array("connectivity", connectivity) + data_array("offsets", offsets) +
         data_array("types", types) + "</Cells>\n";
  out += "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

std::vector<std::int64_t> iota_cells(std::size_t n) {
  std::vector<std::int64_t> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = static_cast<std::int64_t>(k);
  return v;
}

constexpr std::uint8_t kVtkVertex = 1;
constexpr std::uint8_t kVtkLine = 3;

}  // namespace

void write_particles_vtu(const std::filesystem::path& path, const Snapshot& s) {
  const std::size_t n = s.id.size();
  std::vector<Vec3> u(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = s.position[i] - s.position0[i];
  std::string pd = data_array("id", s.id) + data_array("diameter", s.diameter) +
                   data_array("displacement", u) + data_array("bonds", s.bonds) +
                   data_array("family", s.family);
  if (s.velocity.size() == n) {
    pd += data_array("velocity", s.velocity) + data_array("angular_velocity", s.omega) +
          data_array("force", s.force) + data_array("torque", s.torque);
  }
  write_file_atomic(
      path, unstructured_grid(fmt::format("cgdem particles: step {} strain {:.6g}; scaled units "
                                          "(D = 1)",
                                          s.step, s.strain),
                              s.position, iota_cells(n), 1, kVtkVertex, pd, ""));
}

void write_bonds_vtu(const std::filesystem::path& path, const Snapshot& s, const BondSnapshot& b) {
  std::vector<std::int64_t> conn(2 * b.i.size());
  for (std::size_t k = 0; k < b.i.size(); ++k) {
    conn[2 * k] = b.i[k];
    conn[2 * k + 1] = b.j[k];
  }
  const std::string cd = data_array("rest_gap", b.rest_gap) + data_array("stretch", b.stretch) +
                         data_array("energy_fraction", b.energy_fraction);
  write_file_atomic(
      path,
      unstructured_grid(fmt::format("cgdem intact bonds: step {} strain {:.6g}", s.step, s.strain),
                        s.position, conn, 2, kVtkLine, data_array("id", s.id), cd));
}

void write_breaks_vtu(const std::filesystem::path& path, const BreakPoints& b) {
  const std::string pd = data_array("strain", b.strain) +
                         data_array("normal_energy", b.normal_energy) +
                         data_array("tangential_energy", b.tangential_energy);
  write_file_atomic(path,
                    unstructured_grid("cgdem breaks so far (midpoints of the pairs)", b.position,
                                      iota_cells(b.position.size()), 1, kVtkVertex, pd, ""));
}

void write_pvd(const std::filesystem::path& path, const std::vector<double>& strains,
               const std::vector<std::string>& files) {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (std::size_t k = 0; k < files.size(); ++k) {
    out += fmt::format("<DataSet timestep=\"{:.10g}\" part=\"0\" file=\"{}\"/>\n", strains[k] + 0.0,
                       files[k]);
  }
  out += "</Collection>\n</VTKFile>\n";
  write_file_atomic(path, out);
}

BreakPoints read_break_points(const std::filesystem::path& breaks_csv) {
  // step,time,strain,id_i,id_j,x,y,z,rest_gap,normal_energy,tangential_energy
  BreakPoints b;
  const std::string text = read_file(breaks_csv);
  std::size_t pos = 0;
  bool header = true;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // a row being written
    const std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    if (line.empty() || line.front() == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    double v[11];
    std::size_t p = 0, k = 0;
    for (; k < 11 && p <= line.size(); ++k) {
      std::size_t q = line.find(',', p);
      if (q == std::string_view::npos) q = line.size();
      if (std::from_chars(line.data() + p, line.data() + q, v[k]).ec != std::errc{}) break;
      p = q + 1;
    }
    if (k != 11)
      throw InputError(breaks_csv.string() + ": malformed row '" + std::string(line) + "'");
    b.position.push_back({v[5], v[6], v[7]});
    b.strain.push_back(v[2]);
    b.normal_energy.push_back(v[9]);
    b.tangential_energy.push_back(v[10]);
  }
  return b;
}

}  // namespace cgdem
