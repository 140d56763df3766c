// tools/ictinus-pack/slurm.cpp: submit the cells, settle their seams, then the
// merge, following each job (slurm.hpp says the completion rule).
#include "slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string_view>
#include <thread>

extern char** environ;

namespace ictinus::pack_tool {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr std::string_view kSubject = "--slurm";

// How long a step may be neither known to Slurm nor marked done before the run
// fails: a new file can take a while to show on a shared filesystem (NFS caches
// folder contents for up to a minute by default).
constexpr std::chrono::seconds kLostGrace{120};
// How long squeue may keep failing (a controller restarting) before the run fails.
constexpr std::chrono::seconds kSqueueGrace{120};

// Each script runs its command (its arguments, so no path is ever parsed by a
// shell) in WORK (sbatch --chdir), and writes its marker only if that exits 0.
constexpr std::string_view kCellScript =
    "#!/bin/sh\n"
    "# Written by ictinus-pack --slurm: one cell of the plan per array task.\n"
    "# Arguments: MARKER EXE cell WORK; the cell is the task's index, MARKER the end\n"
    "# of its marker's name (.ok, or .settle-R.ok in settling round R). Runs in WORK.\n"
    "marker=$1\n"
    "shift\n"
    "\"$@\" \"$SLURM_ARRAY_TASK_ID\" || exit\n"
    ": > \"slurm/cell-$SLURM_ARRAY_TASK_ID$marker\"\n";
constexpr std::string_view kMergeScript =
    "#!/bin/sh\n"
    "# Written by ictinus-pack --slurm: the merge, once every cell is done.\n"
    "# Arguments: EXE merge WORK -o OUT ... Runs in WORK.\n"
    "\"$@\" || exit\n"
    ": > slurm/merge.ok\n";

std::optional<fs::path> find_on_path(std::string_view name) {
  const char* path = std::getenv("PATH");
  std::string_view rest = path ? path : "";
  while (!rest.empty()) {
    const std::size_t colon = rest.find(':');
    const std::string_view folder = rest.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view() : rest.substr(colon + 1);
    if (folder.empty()) continue;
    fs::path candidate = fs::path(folder) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
  }
  return std::nullopt;
}

struct Ran {
  int exit_code = -1;  // 128 + the signal when killed by one
  std::string out, err;
};

// Runs argv[0] (a path) with the arguments argv, stdin from /dev/null, and
// collects its stdout and stderr.
Result<Ran> run(const std::vector<std::string>& argv) {
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) return make_error(kSubject, std::string("pipe: ") + std::strerror(errno));
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]);
    ::close(out[1]);
    return make_error(kSubject, std::string("pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err[1], 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = ::posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  ::close(err[1]);
  if (spawned != 0) {
    ::close(out[0]);
    ::close(err[0]);
    return make_error(kSubject, argv[0] + ": cannot run: " + std::strerror(spawned));
  }

  Ran ran;
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  std::string* sinks[2] = {&ran.out, &ran.err};
  int open = 2;
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buffer[4096];
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, std::size_t(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;  // poll ignores negative descriptors
        --open;
      }
    }
  }
  for (const pollfd& fd : fds)
    if (fd.fd >= 0) ::close(fd.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ran.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return ran;
}

std::string trim(std::string_view s) {
  const std::size_t first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return std::string(s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1));
}

// The line of a tool's stderr that says why it failed: its last "error" line,
// else its last line.
std::string why(const Ran& ran) {
  std::string last, last_error;
  std::size_t start = 0;
  while (start < ran.err.size()) {
    std::size_t end = ran.err.find('\n', start);
    if (end == std::string::npos) end = ran.err.size();
    std::string line = trim(std::string_view(ran.err).substr(start, end - start));
    if (!line.empty()) {
      if (line.find("error") != std::string::npos) last_error = line;
      last = std::move(line);
    }
    start = end + 1;
  }
  if (!last_error.empty()) return last_error;
  return last.empty() ? "exit code " + std::to_string(ran.exit_code) + ", nothing on stderr" : last;
}

// The last non-empty line of a log, for a warning beside the error.
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!trim(line).empty()) last = trim(line);
  return last;
}

Result<void> write_script(const fs::path& path, std::string_view text) {
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) return make_error(path.string(), "cannot write the batch script");
  }
  std::error_code ec;
  fs::permissions(path,
                  fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                      fs::perms::others_exec,
                  ec);
  if (ec) return make_error(path.string(), "cannot make the batch script executable: " + ec.message());
  return {};
}

// sbatch --parsable ... ; the job id it prints ("12", or "12;cluster").
Result<std::string> submit(const fs::path& sbatch, const std::string& what, std::vector<std::string> arguments) {
  arguments.insert(arguments.begin(), {sbatch.string(), "--parsable"});
  Result<Ran> ran = run(arguments);
  if (!ran) return ran.error();
  if (ran->exit_code != 0) return make_error(kSubject, "sbatch refused the " + what + ": \"" + why(*ran) + "\"");
  const std::string id = trim(std::string_view(ran->out).substr(0, ran->out.find(';')));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    return make_error(kSubject, "sbatch printed no job id for the " + what + ": \"" + trim(ran->out) + "\"");
  return id;
}

enum class Phase { kPending, kRunning, kDone, kFailed, kLost };

// A job state as squeue's %T prints it.
Phase phase_of(std::string_view state) {
  if (state == "COMPLETED") return Phase::kDone;
  if (state == "RUNNING" || state == "COMPLETING" || state == "STAGE_OUT" || state == "SIGNALING")
    return Phase::kRunning;
  if (state == "PENDING" || state == "CONFIGURING" || state == "REQUEUED" || state == "REQUEUE_HOLD" ||
      state == "REQUEUE_FED" || state == "RESIZING" || state == "SUSPENDED" || state == "STOPPED" ||
      state == "RESV_DEL_HOLD")
    return Phase::kPending;
  return Phase::kFailed;  // FAILED, CANCELLED, TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, PREEMPTED, BOOT_FAIL, DEADLINE, ...
}

struct Record {
  std::string state;   // squeue's %T: "RUNNING", "FAILED", ...
  std::string reason;  // squeue's %r: "DependencyNeverSatisfied", ...
};

struct Queue {
  std::map<std::uint32_t, Record> tasks;  // an array job's, by index
  std::optional<Record> job;              // a job that is no array (the merge)
};

// What Slurm still knows of job `id`. squeue answers "Invalid job id" once it
// knows none of it: then the queue is empty, not an error.
Result<Queue> read_queue(const fs::path& squeue, const std::string& id) {
  Result<Ran> ran =
      run({squeue.string(), "--noheader", "--array", "--states=all", "--jobs=" + id, "--format=%F|%K|%T|%r"});
  if (!ran) return ran.error();
  Queue queue;
  if (ran->exit_code != 0) {
    if (ran->err.find("Invalid job id") != std::string::npos) return queue;
    return make_error(kSubject, "squeue failed: \"" + why(*ran) + "\"");
  }
  std::size_t start = 0;
  while (start < ran->out.size()) {
    std::size_t end = ran->out.find('\n', start);
    if (end == std::string::npos) end = ran->out.size();
    const std::string line = trim(std::string_view(ran->out).substr(start, end - start));
    start = end + 1;
    std::vector<std::string> field;
    for (std::size_t from = 0;;) {
      const std::size_t bar = line.find('|', from);
      field.push_back(line.substr(from, bar == std::string::npos ? std::string::npos : bar - from));
      if (bar == std::string::npos) break;
      from = bar + 1;
    }
    if (field.size() != 4 || field[0] != id) continue;
    // %T may carry more than the state on some versions ("CANCELLED by 0").
    Record record{field[2].substr(0, field[2].find(' ')), field[3]};
    if (!field[1].empty() && field[1].find_first_not_of("0123456789") == std::string::npos)
      queue.tasks[std::uint32_t(std::stoul(field[1]))] = record;
    else
      queue.job = record;  // %K is "N/A"
  }
  return queue;
}

bool file_exists(const fs::path& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

// sbatch's --array for these indices (ascending): runs as ranges, "0-5" or "3,7-9,42",
// so that a round of many cells stays a short option.
std::string array_indices(const std::vector<std::uint32_t>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    while (j + 1 < cells.size() && cells[j + 1] == cells[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(cells[i]);
    if (j > i) out += '-' + std::to_string(cells[j]);
    i = j + 1;
  }
  return out;
}

// What the steps of one run share.
struct Run {
  const SlurmPack& job;
  const Reporter& reporter;
  fs::path sbatch, squeue;
  fs::path scripts, logs;     // WORK/slurm, WORK/logs
  std::string log_folder;     // `logs` as sbatch's file name patterns take it
  std::string name;           // ictinus-pack's file name, for the commands to rerun by hand
  std::string merge_command;  // the merge, to rerun by hand
  std::chrono::duration<double> poll{2.0};

  // What a cell's log and marker are called: ".settle-R" after "cell-I" in settling
  // round R (0, the first build: nothing), so that no round's overwrites another's.
  static std::string suffix(int round) { return round == 0 ? "" : ".settle-" + std::to_string(round); }

  // squeue for job `id`; a controller that restarts or is busy answers nothing for a
  // while: tolerated for kSqueueGrace.
  Result<Queue> queue(const std::string& id) const {
    const Clock::time_point since = Clock::now();
    for (bool warned = false;; warned = true) {
      Result<Queue> queue = read_queue(squeue, id);
      if (queue || Clock::now() - since > kSqueueGrace) return queue;
      if (!warned) reporter.warn("slurm: " + queue.error().message + "; retrying");
      std::this_thread::sleep_for(poll);
    }
  }

  // Cells (an array job, one task per cell) built in settling round `round`.
  Result<std::string> submit_cells(const std::vector<std::uint32_t>& cells, int round) const {
    const std::string log = log_folder + "/cell-%a" + suffix(round) + ".log";
    std::vector<std::string> arguments = job.sbatch_options;
    arguments.insert(arguments.end(),
                     {"--job-name=ictinus-cells", "--chdir=" + job.work.string(), "--output=" + log, "--error=" + log,
                      "--array=" + array_indices(cells), (scripts / "cell.sh").string(), suffix(round) + ".ok",
                      job.executable.string(), "cell", job.work.string()});
    return submit(sbatch, round == 0 ? "cells" : "cells of settling round " + std::to_string(round), arguments);
  }

  Error cell_error(const std::string& id, std::uint32_t cell, int round, const std::string& what) const {
    const std::string index = std::to_string(cell);
    const fs::path log = logs / ("cell-" + index + suffix(round) + ".log");
    if (const std::string last = last_line(log); !last.empty()) reporter.warn("slurm: cell " + index + ": " + last);
    return make_error(kSubject, "cell " + index + " (job " + id + "_" + index +
                                    (round == 0 ? "" : ", settling round " + std::to_string(round)) + ") " + what +
                                    "; its log: " + log.string() + "; rerun with `" + name + " cell " +
                                    job.work.string() + " " + index + "`, then `" + merge_command +
                                    "` (the other cells go on)");
  }

  // Follows the array job `id` until every one of `cells` is done (its marker, or
  // COMPLETED); a line whenever the counts change.
  Result<void> follow_cells(const std::string& id, const std::vector<std::uint32_t>& cells, int round) const {
    std::vector<bool> done_cell(cells.size(), false);  // sticky: a record may vanish after
    std::map<std::uint32_t, Clock::time_point> lost_since;
    std::string last_counts;
    for (;;) {
      Result<Queue> queue = this->queue(id);
      if (!queue) return queue.error();
      const Clock::time_point now = Clock::now();
      std::size_t done = 0, running = 0, pending = 0;
      for (std::size_t k = 0; k < cells.size(); ++k) {
        const std::uint32_t cell = cells[k];
        const std::string marker = "cell-" + std::to_string(cell) + suffix(round) + ".ok";
        if (!done_cell[k] && file_exists(scripts / marker)) done_cell[k] = true;
        const auto record = queue->tasks.find(cell);
        Phase phase = done_cell[k]                   ? Phase::kDone
                      : record != queue->tasks.end() ? phase_of(record->second.state)
                                                     : Phase::kLost;
        if (phase == Phase::kFailed) return cell_error(id, cell, round, record->second.state);
        if (phase == Phase::kDone) done_cell[k] = true;
        if (phase == Phase::kLost) {
          if (now - lost_since.try_emplace(cell, now).first->second > kLostGrace)
            return cell_error(id, cell, round, "left Slurm's queue without its marker slurm/" + marker);
          phase = Phase::kPending;
        } else {
          lost_since.erase(cell);
        }
        done += phase == Phase::kDone;
        running += phase == Phase::kRunning;
        pending += phase == Phase::kPending;
      }
      reporter.report("cells on slurm", float(done) / float(cells.size()));
      std::string counts = "slurm: job " + id + ": cells " + std::to_string(done) + " done, " +
                           std::to_string(running) + " running, " + std::to_string(pending) + " pending";
      if (counts != last_counts) reporter.info(counts);
      last_counts = std::move(counts);
      if (done == cells.size()) return {};
      std::this_thread::sleep_for(poll);
    }
  }

  // Follows the merge (job `id`) until it wrote its marker (or Slurm says COMPLETED)
  // and OUTPUT exists.
  Result<void> follow_merge(const std::string& id) const {
    const auto merge_error = [&](const std::string& what) -> Error {
      const fs::path log = logs / "merge.log";
      if (const std::string last = last_line(log); !last.empty()) reporter.warn("slurm: merge: " + last);
      return make_error(kSubject, "the merge (job " + id + ") " + what + "; its log: " + log.string() +
                                      "; rerun with `" + merge_command + "`");
    };
    const Clock::time_point kNever = Clock::time_point::max();
    Clock::time_point lost_since = kNever;
    std::string last_state;
    for (;;) {
      Result<Queue> queue = this->queue(id);
      if (!queue) return queue.error();
      const Clock::time_point now = Clock::now();
      const bool marked = file_exists(scripts / "merge.ok");
      const Phase merge = marked ? Phase::kDone : queue->job ? phase_of(queue->job->state) : Phase::kLost;
      if (merge == Phase::kDone && file_exists(job.output)) {
        reporter.info("slurm: job " + id + ": merge done: " + job.output.string());
        return {};
      }
      if (merge == Phase::kFailed) return merge_error(queue->job->state);
      if (merge == Phase::kDone || merge == Phase::kLost) {  // no OUTPUT yet, or no record and no marker
        if (lost_since == kNever) lost_since = now;
        if (now - lost_since > kLostGrace)
          return merge_error(merge == Phase::kDone ? "completed but " + job.output.string() + " does not exist"
                                                   : "left Slurm's queue without its marker slurm/merge.ok");
      } else {
        lost_since = kNever;
        const std::string state = merge == Phase::kRunning ? "running" : "pending";
        if (state != last_state) reporter.info("slurm: job " + id + ": merge " + state);
        last_state = state;
      }
      std::this_thread::sleep_for(poll);
    }
  }
};

}  // namespace

Result<void> run_slurm_pack(const SlurmPack& job_in, const Reporter& reporter) {
  SlurmPack job = job_in;
  job.executable = fs::absolute(job.executable);
  job.work = fs::absolute(job.work);
  job.output = fs::absolute(job.output);
  if (job.cells == 0) return make_error(kSubject, job.work.string() + ": the plan has no cells");

  const std::optional<fs::path> sbatch = find_on_path("sbatch");
  if (!sbatch) return make_error(kSubject, "sbatch not found: is Slurm installed and on PATH?");
  const std::optional<fs::path> squeue = find_on_path("squeue");
  if (!squeue) return make_error(kSubject, "squeue not found: is Slurm installed and on PATH?");
  if (!fs::is_directory(job.work)) return make_error(kSubject, job.work.string() + ": no such folder (the plan's)");
  if (job.work.string().find('\\') != std::string::npos)
    return make_error(kSubject, job.work.string() + ": a backslash in WORK turns off sbatch's %a in log names");
  if (::access(job.executable.c_str(), X_OK) != 0)
    return make_error(kSubject, job.executable.string() + ": not an executable");

  Run run{job, reporter, *sbatch, *squeue, job.work / "slurm", job.work / "logs"};
  run.poll = std::chrono::duration<double>(std::max(job.poll_seconds, 0.1));
  // A fresh WORK/slurm: markers of an earlier run must not count for this one.
  std::error_code ec;
  fs::remove_all(run.scripts, ec);
  fs::create_directories(run.scripts, ec);
  if (!ec) fs::create_directories(run.logs, ec);
  if (ec) return make_error(job.work.string(), "cannot make slurm/ and logs/ in it: " + ec.message());
  if (Result<void> w = write_script(run.scripts / "cell.sh", kCellScript); !w) return w;
  if (Result<void> w = write_script(run.scripts / "merge.sh", kMergeScript); !w) return w;

  const std::string work = job.work.string(), out = job.output.string();
  run.name = job.executable.filename().string();
  run.merge_command = run.name + " merge " + work + " -o " + out;
  for (const std::string& a : job.merge_arguments) run.merge_command += " " + a;
  // Log names go through sbatch's file name patterns (%a: the array index), over
  // the whole path, even one given relative to --chdir: a '%' of WORK is written
  // "%%" (a backslash would turn the patterns off, so WORK has none).
  for (const char c : run.logs.string()) run.log_folder += c == '%' ? std::string("%%") : std::string(1, c);

  std::vector<std::uint32_t> cells(job.cells);
  for (std::uint32_t i = 0; i < job.cells; ++i) cells[i] = i;
  Result<std::string> cells_id = run.submit_cells(cells, 0);
  if (!cells_id) return cells_id.error();
  reporter.info("slurm: cells submitted as job " + *cells_id + " (" + std::to_string(job.cells) + " tasks); logs in " +
                run.logs.string() + "; cancel with `scancel " + *cells_id + "`");
  if (Result<void> built = run.follow_cells(*cells_id, cells, 0); !built) return built;

  // The seams settled here, between array jobs (settling only reads the cells'
  // reports): the cells each round lists are built again by the cluster, not one
  // after another by the merge's job (which then finds nothing left to settle).
  for (int round = 1; job.settle; ++round) {
    Result<std::vector<std::uint32_t>> rebuild = job.settle();
    if (!rebuild) return rebuild.error();
    if (rebuild->empty()) break;
    Result<std::string> id = run.submit_cells(*rebuild, round);
    if (!id) return id.error();
    reporter.info("slurm: settling round " + std::to_string(round) + ": " + std::to_string(rebuild->size()) +
                  " cells built again as job " + *id + "; cancel with `scancel " + *id + "`");
    if (Result<void> built = run.follow_cells(*id, *rebuild, round); !built) return built;
  }

  // Ours after the user's options: sbatch takes the last of a repeated option.
  const std::string merge_log = run.log_folder + "/merge.log";
  std::vector<std::string> merge_arguments = job.sbatch_options;
  merge_arguments.insert(merge_arguments.end(), {"--job-name=ictinus-merge", "--chdir=" + work, "--output=" + merge_log,
                                                 "--error=" + merge_log, (run.scripts / "merge.sh").string(),
                                                 job.executable.string(), "merge", work, "-o", out});
  merge_arguments.insert(merge_arguments.end(), job.merge_arguments.begin(), job.merge_arguments.end());
  Result<std::string> merge_id = submit(*sbatch, "merge", merge_arguments);
  if (!merge_id) return merge_id.error();
  reporter.info("slurm: merge submitted as job " + *merge_id + "; cancel with `scancel " + *merge_id + "`");
  return run.follow_merge(*merge_id);
}

}  // namespace ictinus::pack_tool
