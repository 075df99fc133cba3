// sim/run_format_h5.cpp: trajectory.h5, the HDF5 form of trajectory.csv (part of the run-format
// module; sim/run_format.h documents the layout).
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "models/demand.h"
#include "sim/run_format.h"
#include "sim/run_format_h5.h"

namespace uavsim {

namespace fs = std::filesystem;

namespace {

constexpr hsize_t kChunkRows = 65536;

// HDF5's own error stack prints to stderr by default: errors here are reported as exceptions
struct QuietHdf5 {
  QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

// owns one HDF5 id
struct Id {
  hid_t id = H5I_INVALID_HID;
  herr_t (*close)(hid_t) = nullptr;
  Id() = default;
  Id(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id(o.id), close(o.close) { o.id = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    std::swap(id, o.id);
    std::swap(close, o.close);
    return *this;
  }
  ~Id() {
    if (id >= 0 && close) close(id);
  }
  bool ok() const { return id >= 0; }
  operator hid_t() const { return id; }
};

// variable-length UTF-8 strings (h5py reads them as str)
Id vlen_string_type() {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

void set_string_attr(hid_t obj, const char* name, const std::string& value) {
  Id type = vlen_string_type();
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* p = value.c_str();
  H5Awrite(a, type, &p);
}

void set_int_attr(hid_t obj, const char* name, long long value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(H5Acreate2(obj, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(a, H5T_NATIVE_LLONG, &value);
}

}  // namespace

// ---- writing ----

struct H5TrajectoryWriter::Impl {
  QuietHdf5 quiet;
  fs::path file, user_path;
  Id f, group;
  struct Column {
    const char* name;
    hid_t file_type, mem_type;
    std::size_t size;  // bytes per value in memory
    Id ds;
    std::vector<unsigned char> buf;
  };
  std::vector<Column> cols;
  hsize_t rows_written = 0;
  std::size_t rows_buffered = 0;

  [[noreturn]] void fail(const char* what) const {
    throw OutputError(std::string("cannot write HDF5 (") + what + ") to " + user_path.string() +
                      (errno ? ": " + std::string(std::strerror(errno)) : std::string()));
  }

  template <class T>
  void put(std::size_t c, T v) {
    Column& col = cols[c];
    const std::size_t at = col.buf.size();
    col.buf.resize(at + sizeof(T));
    std::memcpy(col.buf.data() + at, &v, sizeof(T));
  }

  void flush() {
    if (rows_buffered == 0) return;
    const hsize_t n = rows_buffered, total = rows_written + n;
    for (Column& c : cols) {
      if (H5Dset_extent(c.ds, &total) < 0) fail("extend");
      Id fspace(H5Dget_space(c.ds), H5Sclose);
      const hsize_t start = rows_written;
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, nullptr, &n, nullptr);
      Id mspace(H5Screate_simple(1, &n, nullptr), H5Sclose);
      if (H5Dwrite(c.ds, c.mem_type, mspace, fspace, H5P_DEFAULT, c.buf.data()) < 0) fail("write");
      c.buf.clear();
    }
    rows_written = total;
    rows_buffered = 0;
  }
};

H5TrajectoryWriter::H5TrajectoryWriter(const fs::path& file, const fs::path& user_path)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.file = file;
  w.user_path = user_path;
  errno = 0;
  w.f = Id(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!w.f.ok()) w.fail("create");
  w.group = Id(H5Gcreate2(w.f, "trajectory", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!w.group.ok()) w.fail("group");
  // one column per trajectory.csv column; the uav column holds the scene index (uav_index),
  // the ids are in /uav_ids
  for (const TrajectoryColumn& c : trajectory_columns()) {
    const std::string name = c.name;
    Impl::Column col{c.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, sizeof(double), {}, {}};
    if (name == "uav") col = {"uav_index", H5T_STD_I32LE, H5T_NATIVE_INT32, 4, {}, {}};
    if (name == "f_l" || name == "f_pitch" || name == "f_yaw")
      col = {c.name, H5T_STD_I8LE, H5T_NATIVE_INT8, 1, {}, {}};
    if (name == "phase") col = {"phase", H5T_STD_U8LE, H5T_NATIVE_UINT8, 1, {}, {}};
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
    Id space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
    Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl, 1, &kChunkRows);
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 1);  // fast; the shuffle filter does most of the work
    col.ds = Id(H5Dcreate2(w.group, col.name, col.file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                H5Dclose);
    if (!col.ds.ok()) w.fail("dataset");
    set_string_attr(col.ds, "units", c.unit);
    w.cols.push_back(std::move(col));
  }
}

H5TrajectoryWriter::~H5TrajectoryWriter() = default;

void H5TrajectoryWriter::append(double t_s, std::span<const TrajectorySample> rows) {
  Impl& w = *impl_;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectorySample& r = rows[i];
    std::size_t c = 0;
    w.put(c++, t_s);
    w.put(c++, static_cast<std::int32_t>(i));
    for (double v : {r.pos_m.x(), r.pos_m.y(), r.pos_m.z(), r.pitch_rad, r.yaw_rad, r.speed_mps,
                     r.pitch_rate_rps, r.yaw_rate_rps})
      w.put(c++, v);
    for (std::int8_t v : {r.f.f_l, r.f.f_pitch, r.f.f_yaw}) w.put(c++, v);
    for (double v : {r.target_m.x(), r.target_m.y(), r.target_m.z()}) w.put(c++, v);
    w.put(c++, static_cast<std::uint8_t>(r.phase));
    ++w.rows_buffered;
  }
  if (w.rows_buffered >= kChunkRows) w.flush();
}

void H5TrajectoryWriter::close(std::span<const std::string> ids, int record_every) {
  Impl& w = *impl_;
  errno = 0;
  w.flush();
  // the ids, the phase names, the format
  {
    Id type = vlen_string_type();
    const hsize_t n = ids.size();
    Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Id ds(H5Dcreate2(w.f, "uav_ids", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    std::vector<const char*> p;
    for (const std::string& s : ids) p.push_back(s.c_str());
    if (!ds.ok() || H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0) w.fail("uav_ids");
  }
  {
    Id type = vlen_string_type();
    std::vector<const char*> names;
    for (Phase p : kAllPhases)
      names.push_back(phase_name(p));
    const hsize_t n = names.size();
    Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Id a(H5Acreate2(w.f, "phase_names", type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!a.ok() || H5Awrite(a, type, names.data()) < 0) w.fail("phase_names");
  }
  set_string_attr(w.f, "format", "uavsim-trajectory/1");
  set_int_attr(w.f, "record_every", record_every);
  for (auto& c : w.cols) c.ds = Id();
  w.group = Id();
  if (H5Fflush(w.f, H5F_SCOPE_GLOBAL) < 0) w.fail("flush");
  hid_t f = w.f.id;
  w.f.id = H5I_INVALID_HID;
  if (H5Fclose(f) < 0) w.fail("close");
}

// ---- reading ----

namespace {

// trajectory.h5 is not what run_scene.json describes: "FILE: what"
[[noreturn]] void bad_h5(const fs::path& file, const std::string& what) {
  throw InputError(file.string() + ": " + what);
}

// /uav_ids must hold run_scene.json's ids, in its order
void check_uav_ids(hid_t f, const fs::path& file, const RunData& run) {
  const std::size_t n = run.uavs.size();
  Id ds(H5Dopen2(f, "uav_ids", H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) bad_h5(file, "dataset /uav_ids: missing");
  Id space(H5Dget_space(ds), H5Sclose);
  hsize_t len = 0;
  H5Sget_simple_extent_dims(space, &len, nullptr);
  if (len != n)
    bad_h5(file, "dataset /uav_ids: holds " + std::to_string(len) + " ids, run_scene.json " +
                     std::to_string(n));
  Id type = vlen_string_type();
  std::vector<char*> p(n, nullptr);
  if (H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0)
    bad_h5(file, "dataset /uav_ids: unreadable");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string id = p[i] ? p[i] : "";
    if (id != run.uavs[i].id)
      bad_h5(file, "dataset /uav_ids: entry " + std::to_string(i) + " is \"" + id +
                       "\", run_scene.json says \"" + run.uavs[i].id + "\"");
  }
  H5Dvlen_reclaim(type, space, H5P_DEFAULT, p.data());
}

// the 1-D dataset /trajectory/NAME as raw bytes of mem_type (size bytes each); its length
std::size_t read_column(hid_t f, const fs::path& file, const char* name, hid_t mem_type,
                        std::size_t size, std::vector<unsigned char>& out) {
  Id ds(H5Dopen2(f, (std::string("trajectory/") + name).c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) bad_h5(file, std::string("dataset /trajectory/") + name + ": missing");
  Id space(H5Dget_space(ds), H5Sclose);
  hsize_t len = 0;
  if (H5Sget_simple_extent_ndims(space) != 1)
    bad_h5(file, std::string("dataset /trajectory/") + name + ": must be 1-D");
  H5Sget_simple_extent_dims(space, &len, nullptr);
  out.resize(len * size);
  if (len && H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    bad_h5(file, std::string("dataset /trajectory/") + name + ": unreadable");
  return static_cast<std::size_t>(len);
}

// every trajectory column, in trajectory_columns() order, each as long as t_s; the row count
std::size_t read_columns(hid_t f, const fs::path& file,
                         std::vector<std::vector<unsigned char>>& data) {
  data.assign(kTrajectoryColumnCount, {});
  std::size_t rows = 0;
  std::size_t c = 0;
  for (const TrajectoryColumn& col : trajectory_columns()) {
    const std::string name = col.name;
    std::size_t len;
    if (name == "uav")
      len = read_column(f, file, "uav_index", H5T_NATIVE_INT32, 4, data[c]);
    else if (name == "f_l" || name == "f_pitch" || name == "f_yaw")
      len = read_column(f, file, col.name, H5T_NATIVE_INT8, 1, data[c]);
    else if (name == "phase")
      len = read_column(f, file, "phase", H5T_NATIVE_UINT8, 1, data[c]);
    else
      len = read_column(f, file, col.name, H5T_NATIVE_DOUBLE, 8, data[c]);
    if (c == 0) rows = len;
    if (len != rows)
      bad_h5(file, "dataset /trajectory/" + name + ": " + std::to_string(len) + " rows, t_s has " +
                       std::to_string(rows));
    ++c;
  }
  return rows;
}

// row r of the columns as a sample, checked: its uav_index, finite values, t_s against the
// tick's (a new tick's t_s is appended to run.t_s), trends in -1..1, a known phase
TrajectorySample decode_row(const std::vector<std::vector<unsigned char>>& data, std::size_t r,
                            std::size_t n, const fs::path& file, RunData& run) {
  auto d = [&](std::size_t col, std::size_t row) {
    double v;
    std::memcpy(&v, data[col].data() + row * 8, 8);
    return v;
  };
  const std::string where = "row " + std::to_string(r);
  std::int32_t uav;
  std::memcpy(&uav, data[1].data() + r * 4, 4);
  if (static_cast<std::size_t>(uav) != r % n || uav < 0)
    bad_h5(file, where + ": uav_index is " + std::to_string(uav) + ", expected " +
                     std::to_string(r % n) + " (rows ordered by tick, then by scene index)");
  const double t = d(0, r);
  for (std::size_t k : {0, 2, 3, 4, 5, 6, 7, 8, 9, 13, 14, 15})
    if (!std::isfinite(d(k, r)))
      bad_h5(file, where + ": " + trajectory_columns()[k].name + " is not finite");
  if (r % n == 0) {
    if (!run.t_s.empty() && !(t > run.t_s.back()))
      bad_h5(file, where + ": t_s must increase from tick to tick");
    run.t_s.push_back(t);
  } else if (t != run.t_s.back()) {
    bad_h5(file, where + ": t_s differs from the other rows of the same tick");
  }
  TrajectorySample s;
  s.pos_m = {d(2, r), d(3, r), d(4, r)};
  s.pitch_rad = d(5, r);
  s.yaw_rad = d(6, r);
  s.speed_mps = d(7, r);
  s.pitch_rate_rps = d(8, r);
  s.yaw_rate_rps = d(9, r);
  std::int8_t fv[3];
  for (int k = 0; k < 3; ++k) {
    fv[k] = static_cast<std::int8_t>(data[10 + k][r]);
    if (fv[k] < -1 || fv[k] > 1)
      bad_h5(file, where + ": " + trajectory_columns()[10 + k].name + " must be -1, 0 or 1");
  }
  s.f = Trend{fv[0], fv[1], fv[2]};
  s.target_m = {d(13, r), d(14, r), d(15, r)};
  const unsigned ph = data[16][r];
  if (ph >= kAllPhases.size())
    bad_h5(file, where + ": phase " + std::to_string(ph) + " is not one of phase_names");
  s.phase = static_cast<Phase>(ph);
  return s;
}

}  // namespace

void read_trajectory_h5(const fs::path& file, RunData& run) {
  QuietHdf5 quiet;
  if (H5Fis_hdf5(file.c_str()) <= 0) bad_h5(file, "not an HDF5 file");
  Id f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.ok()) bad_h5(file, "cannot be opened as HDF5");
  const std::size_t n = run.uavs.size();
  check_uav_ids(f, file, run);
  std::vector<std::vector<unsigned char>> data;
  const std::size_t rows = read_columns(f, file, data);
  if (rows == 0) bad_h5(file, "no rows");
  if (rows % n != 0)
    bad_h5(file, "last tick is incomplete (" + std::to_string(rows % n) + " of " +
                     std::to_string(n) + " uavs)");
  run.samples.reserve(rows);
  for (std::size_t r = 0; r < rows; ++r) run.samples.push_back(decode_row(data, r, n, file, run));
}

}  // namespace uavsim
