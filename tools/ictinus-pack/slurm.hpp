// tools/ictinus-pack/slurm.hpp: `ictinus-pack --slurm`, the out-of-core pack's cells
// as one Slurm array job, the seams settled here with the cells each round lists
// built again as an array job of their own, then the merge as a job
// (docs/scale_out.md). Submit and follow only: Slurm schedules, retries nothing.
//
// Two small batch scripts are written under WORK/slurm/ and submitted with
// `sbatch --parsable`; the paths reach them as script arguments (argv), never
// through a shell string, so any spelling of a path is safe. Each script runs its
// command and, only when it exits 0, writes a marker: WORK/slurm/cell-I.ok (in
// settling round R: cell-I.settle-R.ok), WORK/slurm/merge.ok. Logs:
// WORK/logs/cell-I.log (cell-I.settle-R.log), WORK/logs/merge.log.
//
// Completion rule. Without accounting (slurmdbd) a finished job stays known to
// `squeue --states=all` / `scontrol show job` only for MinJobAge (300 s by
// default; sites lower it), then vanishes. So, per poll:
//   - a step whose marker exists is done (for the merge: its marker and OUTPUT);
//   - else a step Slurm still knows is what Slurm says: pending, running,
//     COMPLETED (done), or FAILED / CANCELLED / TIMEOUT / OUT_OF_MEMORY /
//     NODE_FAIL / ... (the run fails, naming the step and its log);
//   - else (no marker, no record) it is lost: tolerated for a grace period (a
//     shared filesystem may show a new file late), then the run fails.
// The run succeeds when the merge is done. Each job is submitted once the one
// before it is done, so none waits on a dependency; cells still queued when a cell
// fails are left to finish, since a cell is idempotent and its result is reused by
// a rerun.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ictinus::pack_tool {

struct SlurmPack {
  std::filesystem::path executable;          // ictinus-pack itself, absolute
  std::filesystem::path work;                // the plan's folder, absolute, on a filesystem the nodes share
  std::filesystem::path output;              // the package merge writes, absolute
  std::uint32_t cells = 0;                   // from the plan
  std::vector<std::string> sbatch_options;   // the user's pass-through options, given to every sbatch
  std::vector<std::string> merge_arguments;  // appended to the merge command (e.g. --report FILE)
  double poll_seconds = 2.0;
  // One round of settling the seams (pipeline::settle_cells): the cells to build
  // again, none once settled. Empty: not settled here (the merge's job would build
  // them again itself, one after another).
  std::function<Result<std::vector<std::uint32_t>>()> settle;
};

// Submits `EXE cell WORK $SLURM_ARRAY_TASK_ID` as one array job (--array=0-(cells-1)),
// follows it until every cell is done, then, while `settle` lists cells, submits
// those as one array job (--array=3,7-9,...) and follows it; then submits
// `EXE merge WORK -o OUT ...` and follows it until it is done. Logs under
// WORK/logs/; progress (reporter.report("cells on slurm", fraction), and an info
// line whenever the counts change: "slurm: job 12: cells 3 done, 2 running, 11
// pending", "slurm: settling round 1: 4 cells built again as job 13"). The user's
// sbatch_options come first, so the options above (--array, --output, --chdir,
// --job-name) win over theirs.
//
// Errors, one line each, starting "--slurm: ": sbatch (or squeue) not on PATH;
// sbatch refusing (its own error line, quoted); a cell, first built or built again
// while settling, that FAILED, was CANCELLED, hit its TIMEOUT, ran OUT_OF_MEMORY,
// ... (its log and how to rerun it by hand); settle's error as it is; a merge that
// never ran or that failed (its log).
Result<void> run_slurm_pack(const SlurmPack& job, const Reporter& reporter);

}  // namespace ictinus::pack_tool
