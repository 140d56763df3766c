// tools/ictinus-pack/slurm.hpp: `ictinus-pack --slurm`, the out-of-core pack's cells
// as one Slurm array job and its merge as a job that depends on them
// (docs/scale_out.md). Submit and follow only: Slurm schedules, retries nothing.
//
// Two small batch scripts are written under WORK/slurm/ and submitted with
// `sbatch --parsable`; the paths reach them as script arguments (argv), never
// through a shell string, so any spelling of a path is safe. Each script runs its
// command and, only when it exits 0, writes a marker: WORK/slurm/cell-I.ok,
// WORK/slurm/merge.ok. Logs: WORK/logs/cell-I.log, WORK/logs/merge.log.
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
// The run succeeds when the merge is done. A merge whose dependency can never be
// satisfied is cancelled (and submitted with --kill-on-invalid-dep=yes, so Slurm
// does so too); cells still queued when a cell fails are left to finish, since a
// cell is idempotent and its result is reused by a rerun.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>

#include <cstdint>
#include <filesystem>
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
};

// Submits `EXE cell WORK $SLURM_ARRAY_TASK_ID` as one array job (--array=0-(cells-1))
// and `EXE merge WORK -o OUT ...` with --dependency=afterok:<array id>, logs under
// WORK/logs/, then follows squeue until the merge job ends, reporting progress
// (reporter.report("cells on slurm", fraction), and an info line whenever the counts
// change: "slurm: job 12: cells 3 done, 2 running, 11 pending"). The user's
// sbatch_options come first, so the options above (--array, --dependency,
// --output, --chdir, --job-name) win over theirs.
//
// Errors, one line each, starting "--slurm: ": sbatch (or squeue, scancel) not
// on PATH; sbatch refusing (its own error line, quoted); a cell that FAILED, was
// CANCELLED, hit its TIMEOUT, ran OUT_OF_MEMORY, ... (its log and how to rerun it
// by hand); a merge that never ran or that failed (its log).
Result<void> run_slurm_pack(const SlurmPack& job, const Reporter& reporter);

}  // namespace ictinus::pack_tool
