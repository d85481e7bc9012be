// liggghts-hearth: the Debian LIGGGHTS 3.8.0 engine plus this project's fix styles.
//
// LIGGGHTS 3.8 has no plugin loader and keeps its style table private
// (Modify::fix_map).  We reach that member through an explicit template
// instantiation (access checks do not apply to template arguments of explicit
// instantiations, [temp.spec]/6), add our creators, and then behave exactly
// like the stock `liggghts` binary: same command line, same signal handling.

#include <mpi.h>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "fix.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"
#include "signal_handling.h"

#include "hearth_styles.h"

using namespace LAMMPS_NS;

namespace {

typedef Fix *(*FixCreatorFn)(LAMMPS *, int, char **);
typedef std::map<std::string, FixCreatorFn> FixMap;

// Tag type naming the private member Modify::fix_map.
struct ModifyFixMapTag {
  typedef FixMap *Modify::*type;
  friend type member_of(ModifyFixMapTag);
};

template <typename Tag, typename Tag::type Member>
struct ExposeMember {
  friend typename Tag::type member_of(Tag) { return Member; }
};

template struct ExposeMember<ModifyFixMapTag, &Modify::fix_map>;

template <typename T>
Fix *create_fix(LAMMPS *lmp, int narg, char **arg) {
  return new T(lmp, narg, arg);
}

void register_hearth_styles(LAMMPS *lmp) {
  FixMap *fix_map = lmp->modify->*member_of(ModifyFixMapTag());
#define HEARTH_FIX_STYLE(key, Class) (*fix_map)[key] = &create_fix<Class>;
  HEARTH_FIX_STYLES
#undef HEARTH_FIX_STYLE
}

void install_signal_handlers() {
  struct sigaction int_action, usr1_action;
  std::memset(&int_action, 0, sizeof(int_action));
  std::memset(&usr1_action, 0, sizeof(usr1_action));
  // LIGGGHTS' own handlers: SIGINT/SIGTERM stop the run cleanly at the next
  // step, SIGUSR1 requests a restart file.  Open MPI turns SIGINT into SIGTERM.
  int_action.sa_handler = SignalHandler::int_handler;
  sigaction(SIGINT, &int_action, nullptr);
  sigaction(SIGTERM, &int_action, nullptr);
  usr1_action.sa_handler = SignalHandler::usr1_handler;
  sigaction(SIGUSR1, &usr1_action, nullptr);
}

}  // namespace

int main(int argc, char **argv) {
  // error->one() ends in MPI_Abort, which drops buffered output: keep the
  // screen line-buffered so the error message reaches a pipe or log.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  install_signal_handlers();
  MPI_Init(&argc, &argv);
  LAMMPS *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  register_hearth_styles(lmp);
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}
