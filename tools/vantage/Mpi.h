#pragma once
// `mpirun -n K vantage run CONFIG` (docs/cli.md, "Distributed runs"): the processes an MPI
// launcher started, as the planning library's Cluster (vantage/planning/Distribution.h). Built
// when CMake finds MPI (VANTAGE_HAVE_MPI); without it, or when no launcher started the program,
// openCluster() gives none and the run is one process's.
#include <memory>

#include "vantage/planning/Distribution.h"

namespace vantage::app {

/// The cluster of the MPI launcher that started this process (Open MPI's mpirun, Slurm's srun
/// with PMIx or PMI-2), MPI initialised; none otherwise.
std::shared_ptr<planning::Cluster> openCluster(int& argc, char**& argv);

/// The end of a distributed run, with the exit code of this process's job. Rank 0 releases
/// the others, or, when work was still out or a rank failed, ends them all with `code`
/// (MPI_Abort). The others finalise. Returns the code to exit with.
int closeCluster(planning::Cluster& cluster, int code);

}  // namespace vantage::app
