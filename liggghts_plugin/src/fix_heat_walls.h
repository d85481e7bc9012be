// fix ID group heat/walls keyword values ...
//
// The walls' thermal data for every fix heat/shells of the deck, stated once:
// the temperatures of primitive walls (wall_temperature, wall_zones by the
// height of the contact point), the curvature of any wall in eq. 7
// (wall_curvature) or of some facets of a mesh (wall_facets) and the walls
// meant to be adiabatic (wall_adiabatic).  The same keywords are
// accepted by fix heat/shells itself; a wall may get its data from one place only.  Does nothing
// per step.  Syntax: liggghts_plugin/README.md.
#ifndef LMP_FIX_HEAT_WALLS_H
#define LMP_FIX_HEAT_WALLS_H

#include <string>
#include <vector>

#include "fix.h"

namespace LAMMPS_NS {

class FixHeatWalls : public Fix {
 public:
  // Temperatures of a primitive wall: zone k takes contact points with
  // limits[k-1] <= z < limits[k] (open-ended at both ends).
  struct PrimitiveTable {
    std::string fix_id;                // the primitive's fix wall/gran ID
    std::vector<double> temperatures;  // [K], one per zone, bottom up
    std::vector<double> limits;        // [m], the zones' upper edges (one fewer)
  };
  // A wall's signed radius for eq. 7.
  struct Curvature {
    std::string id;  // mesh ID or primitive wall fix ID
    double radius;   // [m], > 0 convex, < 0 concave, 0 flat
  };
  // Facets of a mesh with a radius of their own in eq. 7 (a facet group, one
  // wall_facets file): the mesh file's triangles by their index, 0-based in
  // the file's order.
  struct FacetGroup {
    std::string mesh;         // mesh ID (fix mesh/surface)
    double radius;            // [m], signed as Curvature's
    std::string file;         // where the indices were read
    std::vector<int> facets;  // ascending, each once
    int triangles;            // the mesh file's triangles as the file states them (-1: not)
  };
  struct Tables {
    std::vector<PrimitiveTable> primitives;
    std::vector<Curvature> curvatures;
    std::vector<FacetGroup> facet_groups;
    std::vector<std::string> adiabatic;  // walls declared adiabatic (mesh or primitive fix IDs)
    const PrimitiveTable *table(const std::string &fix_id) const;
    const Curvature *curvature(const std::string &id) const;
    bool is_adiabatic(const std::string &id) const;
    // Adds `more`, refusing a wall given twice (`where` names the source).
    void merge(const Tables &more, class Error *error, Fix *owner, const char *where);
  };

  FixHeatWalls(class LAMMPS *, int, char **);
  int setmask() { return 0; }
  const Tables &tables() const { return tables_; }

  // Reads the wall keyword at arg[iarg] into `t`: returns how many arguments
  // it took (keyword and values), 0 if arg[iarg] is no wall keyword.  Errors
  // are reported for `owner`.
  static int parse_keyword(class LAMMPS *lmp, Fix *owner, int iarg, int narg, char **arg,
                           Tables &t);
  static const char *keyword_list() {
    return "wall_temperature, wall_zones, wall_curvature, wall_facets, wall_adiabatic";
  }
  // Stops with "keyword 'K' must be RANGE, got 'GIVEN'" for `owner` (also
  // fix heat/shells' form of that error).
  static void value_error(class LAMMPS *lmp, Fix *owner, const char *keyword, const char *range,
                          const char *given);

 private:
  Tables tables_;
};

}  // namespace LAMMPS_NS

#endif
