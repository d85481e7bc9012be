#include "fix_check_natoms.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "error.h"
#include "fix_heat_shells.h"
#include "force.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixCheckNatoms::FixCheckNatoms(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), expected_(-1), last_count_(0), heat_(NULL), insert_(NULL) {
  if (narg < 4)
    error->fix_error(FLERR, this,
                     "expected 'check/natoms N [expect M]' with N = check "
                     "interval in steps");
  nevery = force->inumeric(FLERR, arg[3]);
  if (nevery < 1) {
    char msg[200];
    std::snprintf(msg, sizeof(msg), "interval N must be >= 1 step, got '%s'", arg[3]);
    error->fix_error(FLERR, this, msg);
  }
  int iarg = 4;
  while (iarg < narg) {
    if (std::strcmp(arg[iarg], "expect") == 0) {
      if (iarg + 2 > narg)
        error->fix_error(FLERR, this, "keyword 'expect' needs a value (atom count >= 0)");
      expected_ = force->inumeric(FLERR, arg[iarg + 1]);
      if (expected_ < 0) {
        char msg[200];
        std::snprintf(msg, sizeof(msg), "keyword 'expect' must be an atom count >= 0, got '%s'",
                      arg[iarg + 1]);
        error->fix_error(FLERR, this, msg);
      }
      iarg += 2;
    } else if (std::strcmp(arg[iarg], "hold_up") == 0 || std::strcmp(arg[iarg], "inserted") == 0) {
      if (iarg + 2 > narg) {
        char msg[200];
        std::snprintf(msg, sizeof(msg), "keyword '%s' needs a fix ID", arg[iarg]);
        error->fix_error(FLERR, this, msg);
      }
      (arg[iarg][0] == 'h' ? heat_id_ : insert_id_) = arg[iarg + 1];
      iarg += 2;
    } else {
      char msg[200];
      std::snprintf(msg, sizeof(msg), "unknown keyword '%s' (accepted: expect, hold_up, inserted)",
                    arg[iarg]);
      error->fix_error(FLERR, this, msg);
    }
  }
  if (!insert_id_.empty() && heat_id_.empty())
    error->fix_error(FLERR, this, "keyword 'inserted' needs 'hold_up HEAT-ID' as well");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
}

int FixCheckNatoms::setmask() { return END_OF_STEP; }

// hold_up: fix heat/shells must update on every check, before it (defined
// earlier), so that its counts are of this very step.
void FixCheckNatoms::init() {
  if (heat_id_.empty()) return;
  const int ih = modify->find_fix(heat_id_.c_str());
  char msg[300];
  if (ih < 0 || std::strcmp(modify->fix[ih]->style, "heat/shells") != 0) {
    std::snprintf(msg, sizeof(msg), "keyword 'hold_up': '%s' is not a fix heat/shells",
                  heat_id_.c_str());
    error->fix_error(FLERR, this, msg);
  }
  heat_ = static_cast<FixHeatShells *>(modify->fix[ih]);
  if (ih > modify->find_fix(id) || nevery % heat_->nevery) {
    std::snprintf(msg, sizeof(msg),
                  "keyword 'hold_up': define this fix after fix heat/shells '%s' and check "
                  "at a multiple of its 'every' (%d steps), got N = %d",
                  heat_id_.c_str(), heat_->nevery, nevery);
    error->fix_error(FLERR, this, msg);
  }
  if (insert_id_.empty()) return;
  const int ii = modify->find_fix(insert_id_.c_str());
  if (ii < 0 || std::strncmp(modify->fix[ii]->style, "insert/", 7) != 0) {
    std::snprintf(msg, sizeof(msg), "keyword 'inserted': '%s' is not a fix insert/...",
                  insert_id_.c_str());
    error->fix_error(FLERR, this, msg);
  }
  insert_ = modify->fix[ii];
}

bigint FixCheckNatoms::count_group() const {
  bigint local = 0;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) local++;
  bigint total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return total;
}

void FixCheckNatoms::check(const char *when) {
  last_count_ = count_group();
  const FixHeatShells::Turnover t =
      heat_ ? heat_->turnover() : FixHeatShells::Turnover{0.0, 0.0, 0.0};
  const bigint turnover = static_cast<bigint>(t.charged) - static_cast<bigint>(t.gone);
  // the count before any turnover (also when a restarted run comes here first)
  if (expected_ < 0) expected_ = last_count_ - turnover;
  const bigint expected = expected_ + turnover;
  char msg[400];
  if (heat_) {
    if (t.gone > t.discharged) {
      std::snprintf(msg, sizeof(msg),
                    "%s step " BIGINT_FORMAT
                    ": %.0f particle(s) left the group without "
                    "passing the discharge height of fix heat/shells '%s' (lost through a "
                    "wall or out of the box)",
                    when, update->ntimestep, t.gone - t.discharged, heat_id_.c_str());
      error->fix_error(FLERR, this, msg);
    }
    if (insert_ && t.charged != insert_->compute_vector(0)) {
      std::snprintf(msg, sizeof(msg),
                    "%s step " BIGINT_FORMAT
                    ": fix heat/shells '%s' saw %.0f particle(s) "
                    "join, fix '%s' inserted %.0f",
                    when, update->ntimestep, heat_id_.c_str(), t.charged, insert_id_.c_str(),
                    insert_->compute_vector(0));
      error->fix_error(FLERR, this, msg);
    }
  }
  if (last_count_ != expected) {
    std::snprintf(msg, sizeof(msg),
                  "%s step " BIGINT_FORMAT ": group holds " BIGINT_FORMAT
                  " atoms, expected " BIGINT_FORMAT " (atoms were lost or added)",
                  when, update->ntimestep, last_count_, expected);
    error->fix_error(FLERR, this, msg);
  }
}

void FixCheckNatoms::setup(int) { check("at setup,"); }

void FixCheckNatoms::end_of_step() { check("at"); }

double FixCheckNatoms::compute_scalar() { return static_cast<double>(last_count_); }
