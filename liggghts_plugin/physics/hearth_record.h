// File formats of the steady-state replay (fix heat/shells keyword `record`,
// program hearth-replay), in one place for writer and reader.
//
// PREFIX.contacts: the thermal model, the particles and, for every thermal
// update of the recorded window, each contact's normal force:
//   magic "HEARTH-CONTACTS6" (16 bytes; version 1 lacked the wall radius,
//   version 2 the cells, version 3 the near contacts, version 4 the facet
//   groups, version 5 the open recordings: versions 3 to 5 are read,
//   without what they lack)
//   int32 ntypes, nwall, nshells
//   double lambda_gas, alpha_A, T_ambient; int32 use_solid, use_gas, pp,
//   loss_exposed_only; double near_cutoff (0: no near contacts)
//   per type 1..ntypes: double lambda, cp, E, nu
//   double kn[ntypes][ntypes]
//   per wall: int32 type, heated; double temperature, radius (eq. 7, signed)
//   int32 nfacet_groups; per group: int32 wall; double radius (wall_facets)
//   double timestep [s]; int64 window_start_step
//   int32 natoms; per atom in tag order: int32 tag, type; double radius, mass
//   int32 ncells, ncell_shells (0 0: the radial model); int64 the conduction
//   interval inside the particles [steps] (cells: every cell_every updates)
//   int32 open (a fed floor: particles join and leave the group); if open:
//   double T_feed [K] (< 0: fed from a stream), T_ref [K] (the ledger's
//   reference, the initial temperature); natoms x 3 doubles, the positions
//   of the particles present at the window's start (tag order)
//   frames to the end of file:
//     int64 step; double dt; int32 nwall_contacts, npairs, has_positions
//     if open: int32 njoined, nleft, nlogged; njoined x (int32 tag, type;
//     double radius, mass): the particles that joined at this update;
//     nleft x int32 tag: those gone since the update before; nlogged x
//     int32 tag: those written to the discharge log after this update.  The
//     per-atom arrays below then hold the particles present at this update
//     (those before, less the gone, with the joined) in tag order
//     nwall_contacts x (int32 tag, int32 wall, double measure)
//     npairs x (int32 tag_i, int32 tag_j, double measure)
//     with facet groups: nwall_contacts x uint8 group (0: the wall's own radius)
//     (measure >= 0: a touching contact's elastic normal force F_n [N];
//     < 0: minus the gap [m] of a near contact, ThermalModel::*_recorded)
//     has_positions: natoms x 3 doubles (tag order)
//     with loss_exposed_only: per atom in tag order uint8 covered (1) or
//     exposed (0) at this update
//     with cells, float32 unit vectors in the space frame: per wall contact
//     from the centre to the contact point (3), per pair from tag_i to
//     tag_j (3); per atom in tag order the rotation vector applied at this
//     update, the sum of omega dt since the last one [rad] (3)
// PREFIX.start.state / PREFIX.end.state: the shells at the window's ends:
//   magic "HEARTH-STATE-V3\0" (version 2 lacked the open states, read as
//   closed); int64 step; int32 nshells, natoms, nwall
//   int32 nodes (cells: the nodes per particle, hearth_oriented.h; 0 radial)
//   int64 last conduction step (cells); int32 open
//   double ledger[nwall + 6] (the batch part of hearth::EnergyLedger::flat():
//   a closed recording holds one fixed set of particles, none charged or
//   gone), open: the whole, double ledger[nwall + 12]
//   per atom in tag order: int32 tag; double T[nshells] (core .. surface);
//   with cells also double node T[nodes], quaternion[4] (w, x, y, z);
//   open: int64 the step it joined (step_seen), int32 logged (1: in the
//   discharge log already)
// Both are written to NAME.part and renamed when complete, so a file under
// its final name is never half-written.  Native byte order (same machine).
#ifndef HEARTH_RECORD_H
#define HEARTH_RECORD_H

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "hearth_thermal_step.h"

namespace hearth {

const char kContactsMagic[17] = "HEARTH-CONTACTS6";
const char kStateMagic[17] = "HEARTH-STATE-V3";
// Facet groups a recording may hold (one uint8 per wall contact names it).
const int kMaxFacetGroups = 255;

class RecordError : public std::runtime_error {
 public:
  explicit RecordError(const std::string &what) : std::runtime_error(what) {}
};

struct WallContactEntry {
  int32_t tag;
  int32_t wall;  // index into ThermalModel::walls
  double F_n;    // elastic normal force [N]; < 0: minus a near contact's gap [m]
};

struct PairContactEntry {
  int32_t tag_i, tag_j;
  double F_n;  // as WallContactEntry's
};

struct RecordedParticle {
  int32_t tag, type;
  double radius, mass;  // [m], [kg]
};

struct ContactFrame {
  int64_t step;
  double dt;  // thermal step ending at `step` [s]
  std::vector<WallContactEntry> walls;
  std::vector<PairContactEntry> pairs;
  std::vector<double> x;  // 3 per particle in tag order, or empty
  // with cells: contact directions (3 per wall contact, 3 per pair) and the
  // rotation of every particle (3 per particle in tag order)
  std::vector<float> wall_u, pair_u, turn;
  std::vector<uint8_t> covered;     // with loss_exposed_only: per particle in tag order
  std::vector<uint8_t> wall_group;  // with facet groups: per wall contact (0: none)
  // open recordings: who joined at this update, who left since the one
  // before, who was written to the discharge log after it
  std::vector<RecordedParticle> joined;
  std::vector<int32_t> left, logged;
};

struct ContactsHeader {
  ThermalModel model;
  double timestep;
  int64_t window_start_step;
  std::vector<RecordedParticle> particles;  // tag order
  int32_t ncells = 0, ncell_shells = 0;     // the cell model (0: radial)
  int64_t conduct_interval = 0;             // [steps], with cells
  bool open = false;                        // a fed floor: particles join and leave
  double T_feed = -1.0, T_ref = 0.0;        // open: feed (< 0: a stream), ledger reference [K]
  std::vector<double> x0;                   // open: the particles' positions at the start
  // whether the frames hold contact directions and rotations (the cell model)
  bool directions() const { return ncells > 0; }
  // recorded with the same model (cells, shells, walls, time step, loss share)
  bool same_model(const ContactsHeader &o) const {
    return ncells == o.ncells && ncell_shells == o.ncell_shells && open == o.open &&
           conduct_interval == o.conduct_interval && timestep == o.timestep &&
           model.walls.size() == o.model.walls.size() &&
           model.facets.size() == o.model.facets.size() && model.nshells == o.model.nshells &&
           model.loss_exposed_only == o.model.loss_exposed_only;
  }
};

struct ShellState {
  int64_t step;
  int nshells;
  int nwall;
  std::vector<double> ledger;  // EnergyLedger::flat()
  std::vector<int32_t> tags;   // tag order
  std::vector<double> T;       // natoms x nshells
  int nodes = 0;               // with cells: per particle
  int64_t last_conduct_step = 0;
  std::vector<double> cellT;  // natoms x nodes
  std::vector<double> q;      // natoms x 4
  bool open = false;          // a fed floor's: the whole ledger, seen and logged
  std::vector<int64_t> seen;  // open: the step each joined
  std::vector<int32_t> logged;
};

// ------------------------------------------------------------ binary I/O

class BinaryFile {
 public:
  BinaryFile(const std::string &path, const char *mode)
      : path_(path), fp_(std::fopen(path.c_str(), mode)) {
    if (!fp_) throw RecordError(path + ": cannot open (" + std::strerror(errno) + ")");
  }
  ~BinaryFile() {
    if (fp_) std::fclose(fp_);
  }
  void close() {
    if (fp_ && std::fclose(fp_) != 0) {
      fp_ = NULL;
      throw RecordError(path_ + ": write failed on close");
    }
    fp_ = NULL;
  }
  template <class T>
  void put(const T &v) {
    write(&v, sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T> &v) {
    if (!v.empty()) write(v.data(), sizeof(T) * v.size());
  }
  void write(const void *p, size_t n) {
    if (std::fwrite(p, 1, n, fp_) != n) throw RecordError(path_ + ": write failed (disk full?)");
  }
  template <class T>
  T get() {
    T v;
    read(&v, sizeof(T));
    return v;
  }
  template <class T>
  void get_vector(std::vector<T> &v, size_t n) {
    v.resize(n);
    if (n) read(v.data(), sizeof(T) * n);
  }
  void read(void *p, size_t n) {
    if (std::fread(p, 1, n, fp_) != n)
      throw RecordError(path_ + ": truncated or not a hearth record file");
  }
  bool at_end() {
    const int c = std::fgetc(fp_);
    if (c == EOF) return true;
    std::ungetc(c, fp_);
    return false;
  }
  const std::string &path() const { return path_; }

 private:
  std::string path_;
  FILE *fp_;
};

// Files are written as PATH.part and renamed when whole, so a file under its
// own name is never half-written (a killed run leaves only .part files).
inline void publish_part(const std::string &path) {
  const std::string part = path + ".part";
  if (std::rename(part.c_str(), path.c_str()) != 0)
    throw RecordError(path + ": cannot rename from " + part + " (" + std::strerror(errno) + ")");
}

// PATH.part written by write(BinaryFile &), closed, then published as PATH.
template <class Write>
void write_whole(const std::string &path, Write write) {
  {
    BinaryFile f(path + ".part", "wb");
    write(f);
    f.close();
  }
  publish_part(path);
}

// The file's magic: this kind, of a version from `oldest` to the current one
// (the magic's last character); returns the version read.
inline char check_magic(BinaryFile &f, const char *magic, char oldest = 0) {
  char got[16];
  f.read(got, 16);
  if (std::memcmp(got, magic, 16) == 0) return magic[15];
  if (oldest && std::memcmp(got, magic, 15) == 0 && got[15] >= oldest && got[15] < magic[15])
    return got[15];
  // same kind, other version: the last magic character is the version
  if (std::memcmp(got, magic, 15) == 0)
    throw RecordError(f.path() + ": format version '" + std::string(1, got[15]) +
                      "', this program reads version" +
                      (oldest ? "s '" + std::string(1, oldest) + "' to '" : std::string(" '")) +
                      std::string(1, magic[15]) + "'; record the window again with this build");
  throw RecordError(f.path() + ": not a " + std::string(magic, 15) + " file");
}

// ----------------------------------------------------------- contacts file

inline void write_contacts_header(BinaryFile &f, const ContactsHeader &h) {
  const ThermalModel &m = h.model;
  const int32_t ntypes = static_cast<int32_t>(m.material.size()) - 1;
  f.write(kContactsMagic, 16);
  f.put<int32_t>(ntypes);
  f.put<int32_t>(static_cast<int32_t>(m.walls.size()));
  f.put<int32_t>(m.nshells);
  f.put(m.lambda_gas);
  f.put(m.alpha_A);
  f.put(m.T_ambient);
  f.put<int32_t>(m.use_solid);
  f.put<int32_t>(m.use_gas);
  f.put<int32_t>(m.particle_particle);
  f.put<int32_t>(m.loss_exposed_only);
  f.put(m.near_cutoff);
  for (int t = 1; t <= ntypes; t++) f.put(m.material[t]);
  for (int a = 1; a <= ntypes; a++)
    for (int b = 1; b <= ntypes; b++) f.put(m.kn[a][b]);
  for (size_t w = 0; w < m.walls.size(); w++) {
    f.put<int32_t>(m.walls[w].type);
    f.put<int32_t>(m.walls[w].heated);
    f.put(m.walls[w].temperature);
    f.put(m.walls[w].radius);
  }
  f.put<int32_t>(static_cast<int32_t>(m.facets.size()));
  for (size_t g = 0; g < m.facets.size(); g++) {
    f.put<int32_t>(m.facets[g].wall);
    f.put(m.facets[g].radius);
  }
  f.put(h.timestep);
  f.put(h.window_start_step);
  f.put<int32_t>(static_cast<int32_t>(h.particles.size()));
  f.put_vector(h.particles);
  f.put(h.ncells);
  f.put(h.ncell_shells);
  f.put(h.conduct_interval);
  f.put<int32_t>(h.open);
  if (!h.open) return;
  if (h.x0.size() != 3 * h.particles.size())
    throw RecordError(f.path() + ": the start positions do not match the particles");
  f.put(h.T_feed);
  f.put(h.T_ref);
  f.put_vector(h.x0);
}

inline ContactsHeader read_contacts_header(BinaryFile &f) {
  // version 3 (before the near contacts) reads with near_cutoff 0, versions
  // 3 and 4 (before the facet groups) without groups
  const char version = check_magic(f, kContactsMagic, '3');
  const bool v3 = version == '3';
  ContactsHeader h;
  ThermalModel &m = h.model;
  const int ntypes = f.get<int32_t>();
  const int nwall = f.get<int32_t>();
  m.nshells = f.get<int32_t>();
  if (ntypes < 1 || ntypes > 1000 || nwall < 0 || nwall > 10000 || m.nshells < 1)
    throw RecordError(f.path() + ": corrupt header");
  m.lambda_gas = f.get<double>();
  m.alpha_A = f.get<double>();
  m.T_ambient = f.get<double>();
  m.use_solid = f.get<int32_t>() != 0;
  m.use_gas = f.get<int32_t>() != 0;
  m.particle_particle = f.get<int32_t>() != 0;
  m.loss_exposed_only = f.get<int32_t>() != 0;
  m.near_cutoff = v3 ? 0.0 : f.get<double>();
  if (!(m.near_cutoff >= 0.0 && m.near_cutoff <= kNearCutoffMax))
    throw RecordError(f.path() + ": corrupt header (near_cutoff)");
  m.material.resize(ntypes + 1);
  for (int t = 1; t <= ntypes; t++) m.material[t] = f.get<Material>();
  m.kn.assign(ntypes + 1, std::vector<double>(ntypes + 1, 0.0));
  for (int a = 1; a <= ntypes; a++)
    for (int b = 1; b <= ntypes; b++) m.kn[a][b] = f.get<double>();
  m.walls.resize(nwall);
  for (int w = 0; w < nwall; w++) {
    m.walls[w].type = f.get<int32_t>();
    m.walls[w].heated = f.get<int32_t>() != 0;
    m.walls[w].temperature = f.get<double>();
    m.walls[w].radius = f.get<double>();
  }
  const int ngroups = version >= '5' ? f.get<int32_t>() : 0;
  if (ngroups < 0 || ngroups > kMaxFacetGroups)
    throw RecordError(f.path() + ": corrupt header (facet groups)");
  m.facets.resize(ngroups);
  for (int g = 0; g < ngroups; g++) {
    m.facets[g].wall = f.get<int32_t>();
    m.facets[g].radius = f.get<double>();
    if (m.facets[g].wall < 0 || m.facets[g].wall >= nwall)
      throw RecordError(f.path() + ": corrupt header (facet group wall)");
  }
  h.timestep = f.get<double>();
  h.window_start_step = f.get<int64_t>();
  const int natoms = f.get<int32_t>();
  if (natoms < 0 || (natoms < 1 && version < '6'))
    throw RecordError(f.path() + ": corrupt header (no particles)");
  f.get_vector(h.particles, natoms);
  h.ncells = f.get<int32_t>();
  h.ncell_shells = f.get<int32_t>();
  h.conduct_interval = f.get<int64_t>();
  if (h.ncells < 0 || h.ncell_shells < 0 || h.ncell_shells > m.nshells ||
      (h.ncells > 0 && (h.ncell_shells < 1 || h.conduct_interval < 1)))
    throw RecordError(f.path() + ": corrupt header (cells)");
  h.open = version >= '6' && f.get<int32_t>() != 0;
  if (!h.open && natoms < 1) throw RecordError(f.path() + ": corrupt header (no particles)");
  if (!h.open) return h;
  h.T_feed = f.get<double>();
  h.T_ref = f.get<double>();
  f.get_vector(h.x0, 3 * h.particles.size());
  return h;
}

// Frames of a header: whether they hold directions (cells), exposures and
// facet groups.
struct FrameLayout {
  bool cells, exposure, groups, open;
  FrameLayout() : cells(false), exposure(false), groups(false), open(false) {}
  explicit FrameLayout(const ContactsHeader &h)
      : cells(h.directions()),
        exposure(h.model.loss_exposed_only),
        groups(!h.model.facets.empty()),
        open(h.open) {}
};

inline void write_frame(BinaryFile &f, const ContactFrame &fr, const FrameLayout &layout) {
  const bool cells = layout.cells, exposure = layout.exposure;
  f.put(fr.step);
  f.put(fr.dt);
  f.put<int32_t>(static_cast<int32_t>(fr.walls.size()));
  f.put<int32_t>(static_cast<int32_t>(fr.pairs.size()));
  f.put<int32_t>(fr.x.empty() ? 0 : 1);
  if (layout.open) {
    f.put<int32_t>(static_cast<int32_t>(fr.joined.size()));
    f.put<int32_t>(static_cast<int32_t>(fr.left.size()));
    f.put<int32_t>(static_cast<int32_t>(fr.logged.size()));
    f.put_vector(fr.joined);
    f.put_vector(fr.left);
    f.put_vector(fr.logged);
  }
  f.put_vector(fr.walls);
  f.put_vector(fr.pairs);
  f.put_vector(fr.x);
  if (exposure) f.put_vector(fr.covered);
  if (layout.groups) {
    if (fr.wall_group.size() != fr.walls.size())
      throw RecordError(f.path() + ": facet groups do not match the wall contacts");
    f.put_vector(fr.wall_group);
  }
  if (!cells) return;
  if (fr.wall_u.size() != 3 * fr.walls.size() || fr.pair_u.size() != 3 * fr.pairs.size())
    throw RecordError(f.path() + ": contact directions do not match the contacts");
  f.put_vector(fr.wall_u);
  f.put_vector(fr.pair_u);
  f.put_vector(fr.turn);
}

// natoms: the particles present before the frame; an open frame's joined
// and gone change it.
inline bool read_frame(BinaryFile &f, size_t &natoms, const FrameLayout &layout, ContactFrame &fr) {
  const bool cells = layout.cells, exposure = layout.exposure;
  if (f.at_end()) return false;
  fr.step = f.get<int64_t>();
  fr.dt = f.get<double>();
  const int nw = f.get<int32_t>(), np = f.get<int32_t>(), has_x = f.get<int32_t>();
  if (nw < 0 || np < 0) throw RecordError(f.path() + ": corrupt frame");
  fr.joined.clear();
  fr.left.clear();
  fr.logged.clear();
  if (layout.open) {
    const int nj = f.get<int32_t>(), nl = f.get<int32_t>(), ng = f.get<int32_t>();
    if (nj < 0 || nl < 0 || ng < 0 || static_cast<size_t>(nl) > natoms)
      throw RecordError(f.path() + ": corrupt frame (joined and gone)");
    f.get_vector(fr.joined, nj);
    f.get_vector(fr.left, nl);
    f.get_vector(fr.logged, ng);
    natoms = natoms - nl + nj;
  }
  f.get_vector(fr.walls, nw);
  f.get_vector(fr.pairs, np);
  f.get_vector(fr.x, has_x ? 3 * natoms : 0);
  f.get_vector(fr.covered, exposure ? natoms : 0);
  f.get_vector(fr.wall_group, layout.groups ? nw : 0);
  f.get_vector(fr.wall_u, cells ? 3 * nw : 0);
  f.get_vector(fr.pair_u, cells ? 3 * np : 0);
  f.get_vector(fr.turn, cells ? 3 * natoms : 0);
  return true;
}

// -------------------------------------------------------------- state file

inline void write_state(const std::string &path, const ShellState &s) {
  const std::string part = path + ".part";
  write_whole(path, [&](BinaryFile &f) {
    f.write(kStateMagic, 16);
    f.put(s.step);
    f.put<int32_t>(s.nshells);
    f.put<int32_t>(static_cast<int32_t>(s.tags.size()));
    f.put<int32_t>(s.nwall);
    f.put<int32_t>(s.nodes);
    f.put(s.last_conduct_step);
    f.put<int32_t>(s.open);
    if (s.ledger.size() != static_cast<size_t>(s.open ? EnergyLedger::size(s.nwall)
                                                      : EnergyLedger::batch_size(s.nwall)))
      throw RecordError(part + ": the ledger does not match the state (open or closed)");
    if (s.open && (s.seen.size() != s.tags.size() || s.logged.size() != s.tags.size()))
      throw RecordError(part + ": the open state's steps seen do not match the particles");
    f.put_vector(s.ledger);
    for (size_t i = 0; i < s.tags.size(); i++) {
      f.put(s.tags[i]);
      f.write(&s.T[i * s.nshells], sizeof(double) * s.nshells);
      if (s.nodes > 0) {
        f.write(&s.cellT[i * s.nodes], sizeof(double) * s.nodes);
        f.write(&s.q[i * 4], sizeof(double) * 4);
      }
      if (!s.open) continue;
      f.put(s.seen[i]);
      f.put(s.logged[i]);
    }
  });
}

inline ShellState read_state(const std::string &path) {
  BinaryFile f(path, "rb");
  // the version is the magic's 15th character ("HEARTH-STATE-V2", "-V3")
  char magic[16];
  f.read(magic, 16);
  const char version = magic[14];
  if (std::memcmp(magic, kStateMagic, 14) != 0 || magic[15] != 0)
    throw RecordError(path + ": not a HEARTH-STATE file");
  if (version < '2' || version > kStateMagic[14])
    throw RecordError(path + ": state format version '" + std::string(1, version) +
                      "', this program reads versions '2' to '" + std::string(1, kStateMagic[14]) +
                      "'; record the window again with "
                      "this build");
  ShellState s;
  s.step = f.get<int64_t>();
  s.nshells = f.get<int32_t>();
  const int natoms = f.get<int32_t>();
  s.nwall = f.get<int32_t>();
  s.nodes = f.get<int32_t>();
  s.last_conduct_step = f.get<int64_t>();
  s.open = version >= '3' && f.get<int32_t>() != 0;
  if (s.nshells < 1 || natoms < (s.open ? 0 : 1) || s.nwall < 0 || s.nodes < 0)
    throw RecordError(path + ": corrupt header");
  f.get_vector(s.ledger, s.open ? EnergyLedger::size(s.nwall) : EnergyLedger::batch_size(s.nwall));
  if (s.open) {
    s.seen.resize(natoms);
    s.logged.resize(natoms);
  }
  s.tags.resize(natoms);
  s.T.resize(static_cast<size_t>(natoms) * s.nshells);
  for (int i = 0; i < natoms; i++) {
    s.tags[i] = f.get<int32_t>();
    f.read(&s.T[static_cast<size_t>(i) * s.nshells], sizeof(double) * s.nshells);
    if (s.nodes > 0) {
      s.cellT.resize(static_cast<size_t>(natoms) * s.nodes);
      s.q.resize(static_cast<size_t>(natoms) * 4);
      f.read(&s.cellT[static_cast<size_t>(i) * s.nodes], sizeof(double) * s.nodes);
      f.read(&s.q[static_cast<size_t>(i) * 4], sizeof(double) * 4);
    }
    if (!s.open) continue;
    s.seen[i] = f.get<int64_t>();
    s.logged[i] = f.get<int32_t>();
  }
  return s;
}

}  // namespace hearth

#endif
