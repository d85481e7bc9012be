// fix heat/shells: its walls (every mesh and primitive of the fix wall/gran
// instances, their thermal data and curvatures), the materials, and the
// sampling of a particle's wall contacts for the bed step.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_contact_history_mesh.h"
#include "fix_heat_shells.h"
#include "fix_mesh_surface.h"
#include "fix_property_global.h"
#include "fix_wall_gran.h"
#include "modify.h"
#include "primitive_wall.h"
#include "tri_mesh.h"

using namespace LAMMPS_NS;

// Every mesh of the fix wall/gran that holds meshes (LIGGGHTS 3.8 allows
// one) is one heat partner with its own temperature, and so is every
// primitive wall, or each height zone of it (keyword wall_zones).  The list is fixed when this fix
// is created (the global vector has one entry per wall) and checked again at init.
// The walls of the fix wall/gran instances defined so far, in their order.
void FixHeatShells::find_walls(std::vector<Wall> &found) const {
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *f = modify->fix[ifix];
    if (std::strncmp(f->style, "wall/gran", 9) != 0) continue;
    FixWallGran *wall = static_cast<FixWallGran *>(f);
    if (!wall->is_mesh_wall()) {
      const FixHeatWalls::PrimitiveTable *table = wall_tables_.table(f->id);
      const int nzones = table ? static_cast<int>(table->temperatures.size()) : 1;
      for (int z = 0; z < nzones; z++) {
        Wall w;
        w.name = f->id;
        if (nzones > 1) {
          char suffix[32];
          std::snprintf(suffix, sizeof(suffix), " zone %d", z + 1);
          w.name += suffix;
        }
        w.mesh = NULL;
        w.primitive = wall;
        w.z_low = z > 0 ? table->limits[z - 1] : -HUGE_VAL;
        w.z_high = z < nzones - 1 ? table->limits[z] : HUGE_VAL;
        w.zone = z;
        found.push_back(w);
      }
      continue;
    }
    for (int m = 0; m < wall->n_meshes(); m++) {
      FixMeshSurface *mesh = wall->mesh_list()[m];
      bool dup = false;
      for (size_t w = 0; w < found.size(); w++) dup = dup || found[w].mesh == mesh;
      if (dup) continue;
      Wall w;
      w.name = mesh->id;
      w.mesh = mesh;
      w.primitive = NULL;
      w.z_low = -HUGE_VAL;
      w.z_high = HUGE_VAL;
      w.zone = 0;
      found.push_back(w);
    }
  }
}

void FixHeatShells::collect_walls(bool at_init) {
  std::vector<Wall> found;
  find_walls(found);
  check_wall_keywords(found);
  if (!at_init) {
    walls_ = found;
    return;
  }
  bool same = found.size() == walls_.size();
  for (size_t w = 0; same && w < found.size(); w++) same = found[w].name == walls_[w].name;
  if (!same) {
    std::string before, now;
    for (size_t w = 0; w < walls_.size(); w++) before += " '" + walls_[w].name + "'";
    for (size_t w = 0; w < found.size(); w++) now += " '" + found[w].name + "'";
    char msg[1024];
    std::snprintf(msg, sizeof(msg),
                  "the walls changed since this fix was defined (then:%s; now:%s); "
                  "define every fix wall/gran before fix heat/shells",
                  before.empty() ? " none" : before.c_str(), now.empty() ? " none" : now.c_str());
    error->fix_error(FLERR, this, msg);
  }
  // an init without a setup after it (write_restart, run ... pre no) keeps
  // the facet lookups built at the last setup
  for (size_t w = 0; w < found.size(); w++) found[w].facet_group.swap(walls_[w].facet_group);
  walls_ = found;
  wall_thermal_data();
  wall_facet_groups();
}

// The facet groups (keyword wall_facets) into model_.facets: each names a
// mesh wall.  Their facets are checked and looked up at setup.
void FixHeatShells::wall_facet_groups() {
  model_.facets.clear();
  const std::vector<FixHeatWalls::FacetGroup> &groups = wall_tables_.facet_groups;
  if (groups.size() > static_cast<size_t>(hearth::kMaxFacetGroups))
    error->fix_error(FLERR, this, "keyword wall_facets: at most 255 facet groups");
  for (size_t g = 0; g < groups.size(); g++) {
    int w = -1;
    for (size_t k = 0; k < walls_.size(); k++)
      if (walls_[k].mesh && walls_[k].name == groups[g].mesh) w = static_cast<int>(k);
    if (w < 0) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_facets: '%s' is no mesh of a fix wall/gran defined before "
                    "this fix",
                    groups[g].mesh.c_str());
      error->fix_error(FLERR, this, msg);
    }
    hearth::FacetGroup thermal = {w, groups[g].radius};
    model_.facets.push_back(thermal);
  }
}

// Each mesh's lookup of its facet groups by facet index, once the meshes are
// set up: the facets exist (the mesh file's triangles, 0-based) and belong to
// one group only.
void FixHeatShells::wall_facet_lookup() {
  for (size_t w = 0; w < walls_.size(); w++) walls_[w].facet_group.clear();
  const std::vector<FixHeatWalls::FacetGroup> &groups = wall_tables_.facet_groups;
  char msg[1024];
  for (size_t g = 0; g < model_.facets.size(); g++) {
    Wall &wall = walls_[model_.facets[g].wall];
    const int nfacets = wall.mesh->triMesh()->sizeGlobal();
    if (groups[g].triangles >= 0 && groups[g].triangles != nfacets) {
      // LIGGGHTS numbers the triangles it kept: one dropped (degenerate or a
      // duplicate) shifts every later index
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_facets: %s was written for %d triangles; mesh '%s' has %d "
                    "(did fix mesh/surface drop degenerate or duplicate ones?)",
                    groups[g].file.c_str(), groups[g].triangles, wall.name.c_str(), nfacets);
      error->fix_error(FLERR, this, msg);
    }
    if (wall.facet_group.empty()) wall.facet_group.assign(nfacets, 0);
    for (size_t k = 0; k < groups[g].facets.size(); k++) {
      const int f = groups[g].facets[k];
      if (f >= nfacets) {
        std::snprintf(msg, sizeof(msg),
                      "keyword wall_facets: %s lists facet %d; mesh '%s' has %d facets "
                      "(0 to %d)",
                      groups[g].file.c_str(), f, wall.name.c_str(), nfacets, nfacets - 1);
        error->fix_error(FLERR, this, msg);
      }
      if (wall.facet_group[f] != 0) {
        std::snprintf(msg, sizeof(msg),
                      "keyword wall_facets: facet %d of mesh '%s' is in two groups (%s and %s)", f,
                      wall.name.c_str(), groups[wall.facet_group[f] - 1].file.c_str(),
                      groups[g].file.c_str());
        error->fix_error(FLERR, this, msg);
      }
      wall.facet_group[f] = static_cast<uint8_t>(g + 1);
    }
  }
}

// Each wall's thermal data: its curvature, temperature (or none, adiabatic)
// and material, into model_.walls.
void FixHeatShells::wall_thermal_data() {
  model_.walls.resize(walls_.size());
  for (size_t w = 0; w < walls_.size(); w++) {
    Wall &wall = walls_[w];
    hearth::ThermalWall &thermal = model_.walls[w];
    thermal.radius = wall_radius(wall);
    if (wall.primitive) {
      bool has_temp = false, unique = true;
      double own = 0.0;
      wall.primitive->wall_temperature_unique(has_temp, unique, own);
      const FixHeatWalls::PrimitiveTable *table = wall_tables_.table(wall.primitive->id);
      if (table && has_temp) {
        char msg[512];
        std::snprintf(msg, sizeof(msg),
                      "primitive wall '%s' has a temperature of its own (fix wall/gran ... "
                      "temperature %g) and one from this fix (wall_temperature or "
                      "wall_zones); give it once",
                      wall.primitive->id, own);
        error->fix_error(FLERR, this, msg);
      }
      thermal.type = wall.primitive->atom_type_wall();
      thermal.heated = table != NULL || has_temp;
      thermal.temperature = table ? table->temperatures[wall.zone] : has_temp ? own : 0.0;
      check_adiabatic("primitive wall", wall.primitive->id, thermal.heated,
                      "keyword wall_temperature or wall_zones");
      continue;
    }
    ScalarContainer<double> *temp =
        wall.mesh->triMesh()->prop().getGlobalProperty<ScalarContainer<double>>("Temp");
    thermal.type = wall.mesh->atomTypeWall();
    thermal.heated = temp != NULL;
    thermal.temperature = temp ? (*temp)(0) : 0.0;
    check_adiabatic("mesh", wall.name, thermal.heated, "fix mesh/surface ... temperature T");
    if (!wall.mesh->contactHistory()) {
      char msg[512];
      std::snprintf(msg, sizeof(msg), "mesh '%s' keeps no contact history", wall.name.c_str());
      error->fix_error(FLERR, this, msg);
    }
  }
}

// A wall without a temperature exchanges no heat: keyword wall_adiabatic
// says it is meant, else a warning says so once (rank 0).  A wall declared
// adiabatic must have no temperature.
void FixHeatShells::check_adiabatic(const char *kind, const std::string &id, bool heated,
                                    const char *how) const {
  const bool declared = wall_tables_.is_adiabatic(id);
  char msg[512];
  if (declared && heated) {
    std::snprintf(msg, sizeof(msg),
                  "keyword wall_adiabatic: %s '%s' has a temperature; give it either a "
                  "temperature or wall_adiabatic",
                  kind, id.c_str());
    error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
  }
  if (heated || declared || comm->me != 0) return;
  std::snprintf(msg, sizeof(msg),
                "fix heat/shells: %s '%s' has no temperature (%s); it is treated as adiabatic "
                "(keyword wall_adiabatic %s: meant so, no warning)",
                kind, id.c_str(), how, id.c_str());
  error->warning(FLERR, msg);
}

// The keywords wall_temperature, wall_zones, wall_adiabatic and
// wall_curvature name walls that exist, of the kind they apply to.
void FixHeatShells::check_wall_keywords(const std::vector<Wall> &found) const {
  std::string primitives, meshes;
  for (size_t w = 0; w < found.size(); w++) {
    if (found[w].primitive && (w == 0 || found[w - 1].primitive != found[w].primitive))
      primitives += std::string(" ") + found[w].primitive->id;
    if (found[w].mesh) meshes += " " + found[w].name;
  }
  if (primitives.empty()) primitives = " none";
  if (meshes.empty()) meshes = " none";
  char msg[1024];
  for (size_t k = 0; k < wall_tables_.primitives.size(); k++) {
    const std::string &id = wall_tables_.primitives[k].fix_id;
    bool ok = false;
    for (size_t w = 0; w < found.size(); w++)
      ok = ok || (found[w].primitive && id == found[w].primitive->id);
    if (ok) continue;
    const int ifix = modify->find_fix(id.c_str());
    if (ifix >= 0 && std::strncmp(modify->fix[ifix]->style, "wall/gran", 9) == 0)
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_temperature/wall_zones: '%s' is a mesh wall; a mesh "
                    "gets its temperature from fix mesh/surface ... temperature T",
                    id.c_str());
    else
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_temperature/wall_zones: no primitive fix wall/gran "
                    "'%s' defined before this fix (primitive walls:%s)",
                    id.c_str(), primitives.c_str());
    error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
  }
  // a wall keyword that names any wall, mesh or primitive
  auto require_wall = [&](const char *keyword, const std::string &id) {
    for (size_t w = 0; w < found.size(); w++)
      if (found[w].mesh ? id == found[w].name : id == found[w].primitive->id) return;
    std::snprintf(msg, sizeof(msg), "keyword %s: no wall '%s' (meshes:%s; primitive walls:%s)",
                  keyword, id.c_str(), meshes.c_str(), primitives.c_str());
    error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
  };
  for (size_t k = 0; k < wall_tables_.adiabatic.size(); k++)
    require_wall("wall_adiabatic", wall_tables_.adiabatic[k]);
  for (size_t k = 0; k < wall_tables_.curvatures.size(); k++)
    require_wall("wall_curvature", wall_tables_.curvatures[k].id);
}

// Signed radius of eq. 7 for wall w: keyword wall_curvature, else flat for a
// mesh or a plane; a primitive cylinder is curved by its own radius, concave
// (the particles inside) unless wall_curvature gives +radius (or flat).
double FixHeatShells::wall_radius(const Wall &w) {
  const std::string id = w.mesh ? w.name : std::string(w.primitive->id);
  const FixHeatWalls::Curvature *given = wall_tables_.curvature(id);
  if (w.mesh) return given ? given->radius : 0.0;
  PrimitiveWall *pw = w.primitive->primitiveWall();
  char msg[512];
  if (pw->axis() < 0) {
    if (given && given->radius != 0.0) {
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_curvature: primitive wall '%s' is a plane (flat); "
                    "got radius %g m",
                    id.c_str(), given->radius);
      error->fix_error(FLERR, this, msg);
    }
    return 0.0;
  }
  // The cylinder's radius, read through the public contact function: its
  // axis passes through the point `centre`; a point 1 um off the axis
  // (inside) lies R - 1 um from the surface.
  double origin[3] = {0.0, 0.0, 0.0}, centre[3], delta[3];
  pw->calcRadialDistance(origin, centre);
  for (int d = 0; d < 3; d++) centre[d] = -centre[d];
  const double eps = 1.0e-6;
  double probe[3] = {centre[0], centre[1], centre[2]};
  probe[(pw->axis() + 1) % 3] += eps;
  const double R = pw->resolveContact(probe, 0.0, delta) + eps;
  if (!given) return -R;
  if (given->radius == 0.0) return 0.0;  // flat: eq. 7 with an infinite radius, as asked
  if (std::fabs(std::fabs(given->radius) - R) > 1.0e-9 * R) {
    std::snprintf(msg, sizeof(msg),
                  "keyword wall_curvature: primitive cylinder '%s' has radius %g m; got "
                  "%g (accepted: +%g for particles outside, -%g inside, or flat)",
                  id.c_str(), R, given->radius, R, R);
    error->fix_error(FLERR, this, msg);
  }
  return given->radius;
}

// Material data come from LIGGGHTS' own global properties, so a deck states
// every number once (youngsModulus and poissonsRatio enter eqs. 5-6 only:
// pair_style gran model hooke/stiffness takes its forces from kn and kt).
void FixHeatShells::lookup_materials() {
  const int ntypes = atom->ntypes;
  const char *names[4] = {"thermalConductivity", "thermalCapacity", "youngsModulus",
                          "poissonsRatio"};
  std::vector<double> lambda, cp, E, nu;
  std::vector<double> *targets[4] = {&lambda, &cp, &E, &nu};
  for (int p = 0; p < 4; p++) {
    FixPropertyGlobal *prop = static_cast<FixPropertyGlobal *>(
        modify->find_fix_property(names[p], "property/global", "peratomtype", 0, 0, style, false));
    if (!prop) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "needs the material property '%s' (fix ID all property/global "
                    "%s peratomtype v1 ... v%d)",
                    names[p], names[p], ntypes);
      error->fix_error(FLERR, this, msg);
    }
    if (prop->size_vector < ntypes) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "material property '%s' has %d value(s), needs one per atom "
                    "type (%d)",
                    names[p], prop->size_vector, ntypes);
      error->fix_error(FLERR, this, msg);
    }
    targets[p]->assign(ntypes + 1, 0.0);
    for (int t = 1; t <= ntypes; t++) (*targets[p])[t] = prop->compute_vector(t - 1);
  }
  for (int t = 1; t <= ntypes; t++) {
    char msg[512];
    if (!(lambda[t] >= 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "thermalConductivity of atom type %d must be >= 0 W/(m K), got %g", t,
                    lambda[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(cp[t] > 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "thermalCapacity of atom type %d must be > 0 J/(kg K), got %g", t, cp[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(E[t] > 0.0)) {
      std::snprintf(msg, sizeof(msg), "youngsModulus of atom type %d must be > 0 Pa, got %g", t,
                    E[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(nu[t] > -1.0 && nu[t] < 0.5)) {
      std::snprintf(msg, sizeof(msg), "poissonsRatio of atom type %d must be in (-1, 0.5), got %g",
                    t, nu[t]);
      error->fix_error(FLERR, this, msg);
    }
  }
  // k_n per type pair: F_n = k_n * delta is the elastic normal force
  // (conventions.md 3), as in pair_style gran model hooke/stiffness.
  FixPropertyGlobal *kn = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("kn", "property/global", "peratomtypepair", 0, 0, style, false));
  if (!kn)
    error->fix_error(FLERR, this,
                     "needs the normal stiffness 'kn' (fix ID all property/global kn "
                     "peratomtypepair ...), as used by pair_style gran model "
                     "hooke/stiffness: F_n = kn * overlap");
  if (kn->size_array_rows < ntypes || kn->size_array_cols < ntypes) {
    char msg[256];
    std::snprintf(msg, sizeof(msg), "property 'kn' is %d x %d, needs %d x %d", kn->size_array_rows,
                  kn->size_array_cols, ntypes, ntypes);
    error->fix_error(FLERR, this, msg);
  }
  model_.kn.assign(ntypes + 1, std::vector<double>(ntypes + 1, 0.0));
  for (int a = 1; a <= ntypes; a++)
    for (int b = 1; b <= ntypes; b++) model_.kn[a][b] = kn->compute_array(a - 1, b - 1);
  model_.material.assign(ntypes + 1, hearth::Material());
  for (int t = 1; t <= ntypes; t++) {
    hearth::Material m = {lambda[t], cp[t], E[t], nu[t]};
    model_.material[t] = m;
  }
}

// Eq. 7 with a concave wall needs |R_w| > r_p.
void FixHeatShells::check_concave_walls() {
  double r_local = 0.0, r_max = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) r_local = std::max(r_local, atom->radius[i]);
  MPI_Allreduce(&r_local, &r_max, 1, MPI_DOUBLE, MPI_MAX, world);
  for (size_t w = 0; w < walls_.size(); w++) {
    const double R = model_.walls[w].radius;
    if (R < 0.0 && -R <= r_max) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "wall '%s' is concave with radius %g m, not larger than the largest "
                    "particle radius %g m (eq. 7 needs |R_w| > r_p)",
                    walls_[w].name.c_str(), -R, r_max);
      error->fix_error(FLERR, this, msg);
    }
  }
  for (size_t g = 0; g < model_.facets.size(); g++) {
    const double R = model_.facets[g].radius;
    if (R < 0.0 && -R <= r_max) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_facets: the facets of %s on mesh '%s' are concave with radius "
                    "%g m, not larger than the largest particle radius %g m (eq. 7 needs "
                    "|R_w| > r_p)",
                    wall_tables_.facet_groups[g].file.c_str(),
                    walls_[model_.facets[g].wall].name.c_str(), -R, r_max);
      error->fix_error(FLERR, this, msg);
    }
  }
}

// Particle i's current wall contacts, listed for the bed step (their
// conductances, switches applied).  Contacts are those LIGGGHTS' wall fix
// resolved this step: for a mesh, its contact history after its own
// edge/corner/coplanar de-duplication; for a primitive wall, the same signed
// distance fix wall/gran computes.  While recording, each contact's normal
// force is kept for the replay.
void FixHeatShells::sample_wall_contacts(int i) {
  const double r = atom->radius[i];
  double *xi = atom->x[i];
  const int nwall = static_cast<int>(walls_.size());
  for (int w = 0; w < nwall; w++) {
    if (walls_[w].primitive) {
      // a primitive's zones are consecutive walls: sample it once, at its first
      if (w == 0 || walls_[w - 1].primitive != walls_[w].primitive) sample_primitive_contact(i, w);
      continue;
    }
    FixContactHistoryMesh *hist = walls_[w].mesh->contactHistory();
    TriMesh *mesh = walls_[w].mesh->triMesh();
    const int slots = hist->nneighs(i);
    if (hist->n_partner(i) == 0) continue;
    for (int s = 0; s < slots; s++) {
      const int id_tri = hist->partner(i, s);
      if (id_tri < 0) continue;
      const int itri = mesh->map(id_tri, 0);
      if (itri < 0) continue;
      double delta[3];
      int barysign;
      const double dist = mesh->resolveTriSphereContact(i, itri, r, xi, delta, barysign);
      if (dist >= model_.wall_near_cutoff(r)) continue;  // neither touching nor near
      const std::vector<uint8_t> &groups = walls_[w].facet_group;
      add_wall_contact(i, w, dist, delta, groups.empty() ? 0 : groups[id_tri]);
    }
  }
}

// One primitive wall (walls first .. of its zones): fix wall/gran's signed
// distance (PrimitiveWall::resolveContact, negative when overlapping), the
// zone by the height of the contact point.
void FixHeatShells::sample_primitive_contact(int i, int first) {
  FixWallGran *fix = walls_[first].primitive;
  if (!(atom->mask[i] & fix->groupbit)) return;
  PrimitiveWall *pw = fix->primitiveWall();
  double *xi = atom->x[i];
  double delta[3] = {0.0, 0.0, 0.0};
  const double dist = pw->resolveContact(xi, atom->radius[i], delta);
  if (dist >= model_.wall_near_cutoff(atom->radius[i])) return;  // neither touching nor near
  const double z_contact = xi[2] + delta[2];
  int w = first;
  const int nwall = static_cast<int>(walls_.size());
  while (w + 1 < nwall && walls_[w + 1].primitive == fix && z_contact >= walls_[w].z_high) w++;
  const double R = model_.walls[w].radius;
  if (R != 0.0) {
    // a cylinder: the particle's side must match the curvature's sign
    double radial[3];
    const bool inside = pw->calcRadialDistance(xi, radial) < std::fabs(R);
    if (inside != (R < 0.0)) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "particle %d touches primitive cylinder '%s' from the %s, but its "
                    "curvature is %s (radius %g m); give wall_curvature %s %g",
                    atom->tag[i], fix->id, inside ? "inside" : "outside",
                    R < 0.0 ? "concave" : "convex", R, fix->id, -R);
      error->one(FLERR, msg);
    }
  }
  add_wall_contact(i, w, dist, delta);
}

// One contact of particle i with wall w at the signed distance dist [m]:
// overlapping (dist < 0) with the elastic normal force F_n = k_n (-dist)
// (conventions 3), or near (near_contact) across the gap dist, recorded as
// minus the gap (hearth_record.h).  to_contact: from the particle's centre
// towards the contact point (LIGGGHTS' delta of both contact kinds), the
// surface cell it enters with cells.  group: the facet group of a mesh
// contact (wall_facets), its radius in eq. 7; 0 the wall's own.
void FixHeatShells::add_wall_contact(int i, int w, double dist, const double *to_contact,
                                     int group) {
  const double measure =
      hearth::recorded_measure(model_.kn[atom->type[i]][model_.walls[w].type], dist);
  recorder_->wall_contact(atom->tag[i], w, measure, to_contact, group);
  hearth::BedWallContact c;
  c.i = i;
  c.wall = w;
  c.group = group;
  c.h = model_.wall_recorded(atom->type[i], atom->radius[i], w, measure, group);
  for (int d = 0; d < 3; d++) c.u[d] = to_contact[d];
  contacts_.walls.push_back(c);
}
