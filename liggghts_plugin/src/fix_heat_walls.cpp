// fix heat/walls: parsing of the wall keywords, shared with fix heat/shells.
#include "fix_heat_walls.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "comm.h"
#include "error.h"
#include "force.h"
#include "lammps.h"

using namespace LAMMPS_NS;

namespace {

bool is_word(const char *a, const char *b) { return std::strcmp(a, b) == 0; }

// A wall_facets file (liggghts_plugin/README.md): lines "mesh ID" and
// "radius R" (signed, [m], or flat), optionally "triangles N" (the mesh
// file's count, checked against the mesh), then "facets" and the facet indices,
// non-negative integers separated by white space; '#' to the end of a line
// is a comment.  Empty `error` on success, else what is wrong (file:line).
FixHeatWalls::FacetGroup read_facet_file(const std::string &path, std::string &error) {
  FixHeatWalls::FacetGroup g;
  g.file = path;
  g.radius = 0.0;
  g.triangles = -1;
  std::ifstream in(path.c_str());
  if (!in) {
    error = "cannot open '" + path + "' (" + std::strerror(errno) + ")";
    return g;
  }
  bool have_radius = false, in_facets = false;
  std::string line;
  for (int number = 1; std::getline(in, line); number++) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string word;
    std::ostringstream where;
    where << path << ":" << number << ": ";
    while (words >> word) {
      if (in_facets) {
        char *end = NULL;
        const long v = std::strtol(word.c_str(), &end, 10);
        if (*end != '\0' || v < 0 || v > 2000000000L) {
          error = where.str() +
                  "facet indices must be integers >= 0 (0-based, in the mesh "
                  "file's order), got '" +
                  word + "'";
          return g;
        }
        g.facets.push_back(static_cast<int>(v));
        continue;
      }
      std::string value;
      if (word == "facets") {
        in_facets = true;
      } else if (word == "mesh" && (words >> value)) {
        g.mesh = value;
      } else if (word == "triangles" && (words >> value)) {
        char *end = NULL;
        const long n = std::strtol(value.c_str(), &end, 10);
        if (*end != '\0' || n < 1 || n > 2000000000L) {
          error = where.str() +
                  "triangles must be the mesh file's count of triangles (> 0), got '" + value + "'";
          return g;
        }
        g.triangles = static_cast<int>(n);
      } else if (word == "radius" && (words >> value)) {
        char *end = NULL;
        g.radius = value == "flat" ? 0.0 : std::strtod(value.c_str(), &end);
        if (value != "flat" && (*end != '\0' || !std::isfinite(g.radius))) {
          error = where.str() +
                  "radius must be a signed radius [m] (> 0 convex, < 0 concave) "
                  "or flat, got '" +
                  value + "'";
          return g;
        }
        have_radius = true;
      } else {
        error = where.str() +
                "expected 'mesh ID', 'radius R', 'triangles N' or 'facets' before the facet "
                "indices, got '" +
                word + "'";
        return g;
      }
    }
  }
  if (g.mesh.empty() || !have_radius || !in_facets) {
    error = path + ": needs the lines 'mesh ID', 'radius R' and 'facets' (then the indices)";
    return g;
  }
  std::sort(g.facets.begin(), g.facets.end());
  for (size_t k = 1; k < g.facets.size(); k++)
    if (g.facets[k] == g.facets[k - 1]) {
      std::ostringstream msg;
      msg << path << ": facet " << g.facets[k] << " is listed twice";
      error = msg.str();
      return g;
    }
  if (g.facets.empty()) error = path + ": lists no facet";
  return g;
}

// read_facet_file on rank 0, the group (or the error) broadcast.
FixHeatWalls::FacetGroup broadcast_facet_file(LAMMPS *lmp, const std::string &path,
                                              std::string &error) {
  FixHeatWalls::FacetGroup g;
  if (lmp->comm->me == 0) g = read_facet_file(path, error);
  int sizes[3] = {static_cast<int>(g.facets.size()), static_cast<int>(error.size()),
                  static_cast<int>(g.mesh.size())};
  MPI_Bcast(sizes, 3, MPI_INT, 0, lmp->world);
  g.facets.resize(sizes[0]);
  error.resize(sizes[1]);
  g.mesh.resize(sizes[2]);
  g.file = path;
  MPI_Bcast(&g.radius, 1, MPI_DOUBLE, 0, lmp->world);
  MPI_Bcast(&g.triangles, 1, MPI_INT, 0, lmp->world);
  if (sizes[0] > 0) MPI_Bcast(g.facets.data(), sizes[0], MPI_INT, 0, lmp->world);
  if (sizes[1] > 0) MPI_Bcast(&error[0], sizes[1], MPI_CHAR, 0, lmp->world);
  if (sizes[2] > 0) MPI_Bcast(&g.mesh[0], sizes[2], MPI_CHAR, 0, lmp->world);
  return g;
}

}  // namespace

void FixHeatWalls::value_error(LAMMPS *lmp, Fix *owner, const char *keyword, const char *range,
                               const char *given) {
  char msg[512];
  std::snprintf(msg, sizeof(msg), "keyword '%s' must be %s, got '%s'", keyword, range, given);
  lmp->error->fix_error(FLERR, owner, msg);
}

const FixHeatWalls::PrimitiveTable *FixHeatWalls::Tables::table(const std::string &fix_id) const {
  for (size_t k = 0; k < primitives.size(); k++)
    if (primitives[k].fix_id == fix_id) return &primitives[k];
  return NULL;
}

const FixHeatWalls::Curvature *FixHeatWalls::Tables::curvature(const std::string &id) const {
  for (size_t k = 0; k < curvatures.size(); k++)
    if (curvatures[k].id == id) return &curvatures[k];
  return NULL;
}

bool FixHeatWalls::Tables::is_adiabatic(const std::string &id) const {
  for (size_t k = 0; k < adiabatic.size(); k++)
    if (adiabatic[k] == id) return true;
  return false;
}

void FixHeatWalls::Tables::merge(const Tables &more, Error *error, Fix *owner, const char *where) {
  char msg[512];
  for (size_t k = 0; k < more.primitives.size(); k++) {
    if (table(more.primitives[k].fix_id)) {
      std::snprintf(msg, sizeof(msg),
                    "wall '%s' has a temperature table twice (%s; keywords wall_temperature "
                    "and wall_zones, once per wall)",
                    more.primitives[k].fix_id.c_str(), where);
      error->fix_error(FLERR, owner, msg);
    }
    primitives.push_back(more.primitives[k]);
  }
  for (size_t k = 0; k < more.curvatures.size(); k++) {
    if (curvature(more.curvatures[k].id)) {
      std::snprintf(msg, sizeof(msg),
                    "keyword 'wall_curvature' must be given once per wall, got '%s' twice (%s)",
                    more.curvatures[k].id.c_str(), where);
      error->fix_error(FLERR, owner, msg);
    }
    curvatures.push_back(more.curvatures[k]);
  }
  facet_groups.insert(facet_groups.end(), more.facet_groups.begin(), more.facet_groups.end());
  for (size_t k = 0; k < more.adiabatic.size(); k++) {
    if (is_adiabatic(more.adiabatic[k])) {
      std::snprintf(msg, sizeof(msg),
                    "keyword 'wall_adiabatic' must be given once per wall, got '%s' twice (%s)",
                    more.adiabatic[k].c_str(), where);
      error->fix_error(FLERR, owner, msg);
    }
    adiabatic.push_back(more.adiabatic[k]);
  }
}

int FixHeatWalls::parse_keyword(LAMMPS *lmp, Fix *owner, int iarg, int narg, char **arg,
                                Tables &t) {
  const char *key = arg[iarg];
  const bool temperature = is_word(key, "wall_temperature"), zones = is_word(key, "wall_zones"),
             curvature = is_word(key, "wall_curvature"), adiabatic = is_word(key, "wall_adiabatic"),
             facets = is_word(key, "wall_facets");
  if (!temperature && !zones && !curvature && !adiabatic && !facets) return 0;
  char msg[512];
  int nvalues = adiabatic || facets ? 1 : 2;
  if (zones) {
    // ID N T_1 z_1 T_2 ... z_{N-1} T_N: the count depends on N
    if (iarg + 2 >= narg)
      lmp->error->fix_error(FLERR, owner,
                            "keyword 'wall_zones' needs a wall fix ID and a zone count");
    const int nzones = lmp->force->inumeric(FLERR, arg[iarg + 2]);
    if (nzones < 1 || nzones > 100)
      value_error(lmp, owner, key, "a zone count in [1, 100] (second value)", arg[iarg + 2]);
    nvalues = 2 * nzones + 1;
  }
  if (iarg + nvalues >= narg) {
    std::snprintf(msg, sizeof(msg), "keyword '%s' needs %d value(s)", key, nvalues);
    lmp->error->fix_error(FLERR, owner, msg);
  }
  const char *id = arg[iarg + 1];
  Tables one;
  if (adiabatic) {
    one.adiabatic.push_back(id);
  } else if (facets) {
    // FILE (its mesh, radius and facets) or none
    if (!is_word(id, "none")) {
      std::string problem;
      FacetGroup g = broadcast_facet_file(lmp, id, problem);
      if (!problem.empty()) {
        std::snprintf(msg, sizeof(msg), "keyword 'wall_facets': %s", problem.c_str());
        lmp->error->fix_error(FLERR, owner, msg);
      }
      one.facet_groups.push_back(g);
    }
  } else if (curvature) {
    Curvature c;
    c.id = id;
    const char *a = arg[iarg + 2];
    c.radius = is_word(a, "flat") ? 0.0 : lmp->force->numeric(FLERR, a);
    if (!std::isfinite(c.radius))
      value_error(lmp, owner, key, "a signed radius [m] (> 0 convex, < 0 concave) or flat", a);
    one.curvatures.push_back(c);
  } else {
    PrimitiveTable p;
    p.fix_id = id;
    const int nzones = zones ? lmp->force->inumeric(FLERR, arg[iarg + 2]) : 1;
    const int first = iarg + (zones ? 3 : 2);
    for (int k = 0; k < 2 * nzones - 1; k++) {
      const char *a = arg[first + k];
      const double x = lmp->force->numeric(FLERR, a);
      if (k % 2 == 0) {
        if (!(x > 0.0)) value_error(lmp, owner, key, "zone temperatures > 0 K", a);
        p.temperatures.push_back(x);
      } else {
        if (!p.limits.empty() && !(x > p.limits.back()))
          value_error(lmp, owner, key, "zone limits [m] increasing bottom up", a);
        p.limits.push_back(x);
      }
    }
    one.primitives.push_back(p);
  }
  t.merge(one, lmp->error, owner, "this fix");
  return 1 + nvalues;
}

FixHeatWalls::FixHeatWalls(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  int iarg = 3;
  while (iarg < narg) {
    const int used = parse_keyword(lmp, this, iarg, narg, arg, tables_);
    if (used == 0) {
      char msg[512];
      std::snprintf(msg, sizeof(msg), "unknown keyword '%s' (accepted: %s)", arg[iarg],
                    keyword_list());
      error->fix_error(FLERR, this, msg);
    }
    iarg += used;
  }
  if (iarg == 3)
    error->fix_error(FLERR, this,
                     "needs at least one wall keyword (wall_temperature, "
                     "wall_zones, wall_curvature, wall_facets or wall_adiabatic)");
}
