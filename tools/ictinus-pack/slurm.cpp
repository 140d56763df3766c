// tools/ictinus-pack/slurm.cpp: submit the cells and the merge, then follow them
// (slurm.hpp says the completion rule).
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
    "# Arguments: EXE cell WORK; the cell is the task's index. Runs in WORK.\n"
    "\"$@\" \"$SLURM_ARRAY_TASK_ID\" || exit\n"
    ": > \"slurm/cell-$SLURM_ARRAY_TASK_ID.ok\"\n";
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
  std::map<std::uint32_t, Record> cells;  // by array index
  std::optional<Record> merge;
};

// What Slurm still knows of the two jobs. squeue answers "Invalid job id" once it
// knows neither: then the queue is empty, not an error.
Result<Queue> read_queue(const fs::path& squeue, const std::string& cells_id, const std::string& merge_id) {
  Result<Ran> ran = run({squeue.string(), "--noheader", "--array", "--states=all",
                         "--jobs=" + cells_id + "," + merge_id, "--format=%F|%K|%T|%r"});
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
    if (field.size() != 4) continue;
    // %T may carry more than the state on some versions ("CANCELLED by 0").
    Record record{field[2].substr(0, field[2].find(' ')), field[3]};
    if (field[0] == merge_id) {
      queue.merge = record;
    } else if (field[0] == cells_id && !field[1].empty() &&
               field[1].find_first_not_of("0123456789") == std::string::npos) {
      queue.cells[std::uint32_t(std::stoul(field[1]))] = record;
    }
  }
  return queue;
}

bool file_exists(const fs::path& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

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
  const std::optional<fs::path> scancel = find_on_path("scancel");
  if (!scancel) return make_error(kSubject, "scancel not found: is Slurm installed and on PATH?");
  if (!fs::is_directory(job.work)) return make_error(kSubject, job.work.string() + ": no such folder (the plan's)");
  if (job.work.string().find('\\') != std::string::npos)
    return make_error(kSubject, job.work.string() + ": a backslash in WORK turns off sbatch's %a in log names");
  if (::access(job.executable.c_str(), X_OK) != 0)
    return make_error(kSubject, job.executable.string() + ": not an executable");

  // A fresh WORK/slurm: markers of an earlier run must not count for this one.
  const fs::path scripts = job.work / "slurm";
  const fs::path logs = job.work / "logs";
  std::error_code ec;
  fs::remove_all(scripts, ec);
  fs::create_directories(scripts, ec);
  if (!ec) fs::create_directories(logs, ec);
  if (ec) return make_error(job.work.string(), "cannot make slurm/ and logs/ in it: " + ec.message());
  if (Result<void> w = write_script(scripts / "cell.sh", kCellScript); !w) return w;
  if (Result<void> w = write_script(scripts / "merge.sh", kMergeScript); !w) return w;

  const std::string exe = job.executable.string(), work = job.work.string(), out = job.output.string();
  const std::string name = job.executable.filename().string();
  std::string merge_command = name + " merge " + work + " -o " + out;
  for (const std::string& a : job.merge_arguments) merge_command += " " + a;

  // Ours after the user's options: sbatch takes the last of a repeated option.
  // Log names go through sbatch's file name patterns (%a: the array index), over
  // the whole path, even one given relative to --chdir: a '%' of WORK is written
  // "%%" (a backslash would turn the patterns off, so WORK has none).
  std::string log_folder;
  for (const char c : logs.string()) log_folder += c == '%' ? std::string("%%") : std::string(1, c);
  const std::string cell_log = log_folder + "/cell-%a.log", merge_log = log_folder + "/merge.log";
  std::vector<std::string> cell_arguments = job.sbatch_options;
  cell_arguments.insert(cell_arguments.end(), {"--job-name=ictinus-cells", "--chdir=" + work, "--output=" + cell_log,
                                               "--error=" + cell_log, "--array=0-" + std::to_string(job.cells - 1),
                                               (scripts / "cell.sh").string(), exe, "cell", work});
  Result<std::string> cells_id = submit(*sbatch, "cells", cell_arguments);
  if (!cells_id) return cells_id.error();

  std::vector<std::string> merge_arguments = job.sbatch_options;
  merge_arguments.insert(merge_arguments.end(),
                         {"--job-name=ictinus-merge", "--chdir=" + work, "--output=" + merge_log,
                          "--error=" + merge_log, "--dependency=afterok:" + *cells_id, "--kill-on-invalid-dep=yes",
                          (scripts / "merge.sh").string(), exe, "merge", work, "-o", out});
  merge_arguments.insert(merge_arguments.end(), job.merge_arguments.begin(), job.merge_arguments.end());
  Result<std::string> merge_id = submit(*sbatch, "merge", merge_arguments);
  if (!merge_id) {
    (void)run({scancel->string(), *cells_id});
    return Error{merge_id.error().message + "; the cells' job " + *cells_id + " is cancelled"};
  }
  reporter.info("slurm: cells submitted as job " + *cells_id + " (" + std::to_string(job.cells) +
                " tasks), the merge as job " + *merge_id + "; logs in " + logs.string() + "; cancel with `scancel " +
                *cells_id + " " + *merge_id + "`");

  const auto cancel_merge = [&] { (void)run({scancel->string(), *merge_id}); };
  const auto cell_error = [&](std::uint32_t i, const std::string& what) -> Error {
    const std::string index = std::to_string(i);
    const fs::path log = logs / ("cell-" + index + ".log");
    if (const std::string last = last_line(log); !last.empty()) reporter.warn("slurm: cell " + index + ": " + last);
    cancel_merge();
    return make_error(kSubject, "cell " + index + " (job " + *cells_id + "_" + index + ") " + what +
                                    "; its log: " + log.string() + "; rerun with `" + name + " cell " + work + " " +
                                    index + "`, then `" + merge_command + "` (merge job " + *merge_id +
                                    " cancelled; the other cells go on)");
  };
  const auto merge_error = [&](const std::string& what) -> Error {
    const fs::path log = logs / "merge.log";
    if (const std::string last = last_line(log); !last.empty()) reporter.warn("slurm: merge: " + last);
    return make_error(kSubject, "the merge (job " + *merge_id + ") " + what + "; its log: " + log.string() +
                                    "; rerun with `" + merge_command + "`");
  };

  const std::chrono::duration<double> poll(std::max(job.poll_seconds, 0.1));
  std::vector<bool> cell_done(job.cells, false);  // sticky: a record may vanish after
  std::map<std::uint32_t, Clock::time_point> cell_lost_since;
  // Since when the merge has been lost, or squeue failing; kNever while not.
  const Clock::time_point kNever = Clock::time_point::max();
  Clock::time_point merge_lost_since = kNever, squeue_failing_since = kNever;
  std::string last_counts, last_merge;
  for (;;) {
    Result<Queue> queue = read_queue(*squeue, *cells_id, *merge_id);
    const Clock::time_point now = Clock::now();
    if (!queue) {
      // A controller that restarts or is busy answers nothing for a while.
      if (squeue_failing_since == kNever) {
        squeue_failing_since = now;
        reporter.warn("slurm: " + queue.error().message + "; retrying");
      } else if (now - squeue_failing_since > kSqueueGrace) {
        return queue.error();
      }
      std::this_thread::sleep_for(poll);
      continue;
    }
    squeue_failing_since = kNever;

    std::uint32_t done = 0, running = 0, pending = 0;
    for (std::uint32_t i = 0; i < job.cells; ++i) {
      if (!cell_done[i] && file_exists(scripts / ("cell-" + std::to_string(i) + ".ok"))) cell_done[i] = true;
      const auto record = queue->cells.find(i);
      Phase phase = cell_done[i]                   ? Phase::kDone
                    : record != queue->cells.end() ? phase_of(record->second.state)
                                                   : Phase::kLost;
      if (phase == Phase::kFailed) return cell_error(i, record->second.state);
      if (phase == Phase::kDone) cell_done[i] = true;
      if (phase == Phase::kLost) {
        const Clock::time_point since = cell_lost_since.try_emplace(i, now).first->second;
        if (now - since > kLostGrace)
          return cell_error(i, "left Slurm's queue without its marker slurm/cell-" + std::to_string(i) + ".ok");
        phase = Phase::kPending;
      } else {
        cell_lost_since.erase(i);
      }
      done += phase == Phase::kDone;
      running += phase == Phase::kRunning;
      pending += phase == Phase::kPending;
    }
    reporter.report("cells on slurm", float(done) / float(job.cells));
    std::string counts = "slurm: job " + *cells_id + ": cells " + std::to_string(done) + " done, " +
                         std::to_string(running) + " running, " + std::to_string(pending) + " pending";
    if (counts != last_counts) reporter.info(counts);
    last_counts = std::move(counts);

    // The merge: done when it wrote its marker (or Slurm says COMPLETED) and OUTPUT exists.
    const bool marked = file_exists(scripts / "merge.ok");
    const Phase merge = marked ? Phase::kDone : queue->merge ? phase_of(queue->merge->state) : Phase::kLost;
    if (merge == Phase::kDone && file_exists(job.output)) {
      reporter.info("slurm: job " + *merge_id + ": merge done: " + out);
      return {};
    }
    // A merge cancelled for its dependency (--kill-on-invalid-dep), or waiting on one
    // that can never be met, comes from a cell that failed and that Slurm has since
    // forgotten: name that cell.
    const bool never_runs = merge == Phase::kPending && queue->merge->reason == "DependencyNeverSatisfied";
    if (merge == Phase::kFailed || never_runs) {
      if (never_runs) cancel_merge();
      if (!cell_lost_since.empty())
        return cell_error(cell_lost_since.begin()->first, "left Slurm's queue unfinished, so the merge never ran");
      return merge_error(never_runs
                             ? "never ran (its dependency on job " + *cells_id + " can never be satisfied): cancelled"
                             : queue->merge->state);
    }
    if (merge == Phase::kDone || merge == Phase::kLost) {  // no OUTPUT yet, or no record and no marker
      if (merge_lost_since == kNever) merge_lost_since = now;
      if (now - merge_lost_since > kLostGrace)
        return merge_error(merge == Phase::kDone ? "completed but " + out + " does not exist"
                                                 : "left Slurm's queue without its marker slurm/merge.ok");
    } else {
      merge_lost_since = kNever;
    }
    if (done == job.cells) {
      const std::string state = merge == Phase::kRunning ? "running" : "pending";
      if (state != last_merge) reporter.info("slurm: job " + *merge_id + ": merge " + state);
      last_merge = state;
    }
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace ictinus::pack_tool
