// `ars campaign` as a user runs it: --help, bad input (one line, exit 2, no output folder),
// a campaign killed with SIGKILL and resumed, and the same campaign over 3 MPI ranks, each
// against an uninterrupted one-process run byte for byte.
#include "support/command.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kArs = ARS_BINARY_DIR "/bin/ars";

using Result = ars::test::CommandResult;
using ars::test::slurp;
Result run(const std::string& cmd, const fs::path& dir) { return ars::test::run_command(cmd, dir); }

fs::path fresh(const std::string& name) {
  return ars::test::fresh_folder(fs::path(ARS_BINARY_DIR) / "test-campaign", name);
}

// Fig. 3 cut to 10 s over 6 seeds and two payloads: 12 runs.
void write_campaign(const fs::path& file, int last_seed = 6) {
  std::ofstream(file) << "name: cli_fig3\n"
                         "scenario: " ARS_SOURCE_DIR
                         "/scenarios/fig3_velocity_robust.yaml\n"
                         "seeds: {first: 1, last: " +
                             std::to_string(last_seed) + "}\n" +
                             "sweep:\n  axes:\n"
                             "    - {key: duration, values: [10]}\n"
                             "    - {key: \"events[0].payload_mass\", values: [0.1, 0.3]}\n"
                             "criterion:\n  - {metric: event0_v_z_recovery_s, below: 0.5}\n";
}

const char* kOutputs[] = {"runs.csv", "summary.json", "journal.tsv", "campaign.png"};

long journal_runs(const fs::path& journal) {
  const std::string j = slurp(journal);
  return std::max(0L, static_cast<long>(std::count(j.begin(), j.end(), '\n')) - 1);
}

}  // namespace

TEST_CASE("ars campaign --help prints the usage and exits 0", "[campaign][cli]") {
  const fs::path d = fresh("help");
  const Result r = run(kArs + " campaign --help", d);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("Usage: ars campaign [OPTIONS] FILE"));
  for (const char* o : {"--out", "--seeds", "--jobs", "--resume", "--quiet", "docs/campaigns.md"})
    CHECK_THAT(r.out, Catch::Contains(o));
  CHECK(r.err.empty());
}

TEST_CASE("bad campaign input: one line, exit 2, before any run, no output folder",
          "[campaign][cli]") {
  const fs::path d = fresh("bad");
  const std::string head = "scenario: " ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml\n";
  const std::string crit = "criterion: [{metric: worst_rms_fraction, below: 0.02}]\n";
  const struct {
    const char* what;
    std::string text, expect;
  } cases[] = {
      {"unknown sweep key",
       head + "seeds: [1]\n" + crit + "sweep: {axes: [{key: noise.scale, values: [1, 2]}]}\n",
       "found unknown key 'scale'"},
      {"empty seed list", head + "seeds: []\n" + crit, "seeds: expected at least one seed"},
      {"rejected value",
       head + "seeds: [1]\n" + crit + "sweep: {axes: [{key: model_error.fraction, values: [2]}]}\n",
       "expected a fraction in [0, 1), found '2'"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    std::ofstream(d / "c.yaml") << c.text;
    const Result r =
        run(kArs + " campaign " + (d / "c.yaml").string() + " --out " + (d / "out").string(), d);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::StartsWith("ars campaign: " + (d / "c.yaml").string() + ":") &&
                          Catch::Contains(c.expect));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(!fs::exists(d / "out"));
  }
}

TEST_CASE("a campaign killed with SIGKILL and resumed gives the uninterrupted outputs",
          "[campaign][cli]") {
  const fs::path d = fresh("kill");
  write_campaign(d / "c.yaml");
  const Result whole = run(kArs + " campaign " + (d / "c.yaml").string() + " --out " +
                               (d / "whole").string() + " --jobs 2 --quiet",
                           d);
  INFO(whole.err);
  REQUIRE(whole.status == 0);

  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string c = (d / "c.yaml").string(), out = (d / "killed").string();
    execl(kArs.c_str(), kArs.c_str(), "campaign", c.c_str(), "--out", out.c_str(), "--jobs", "1",
          "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once some runs, not all, are in the journal.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (journal_runs(d / "killed" / "journal.tsv") < 3 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  const long kept = journal_runs(d / "killed" / "journal.tsv");
  CHECK(kept >= 3);
  CHECK(kept < 12);
  CHECK(!fs::exists(d / "killed" / "summary.json"));  // no statistics from part of the runs

  const Result resumed = run(kArs + " campaign " + (d / "c.yaml").string() + " --out " +
                                 (d / "killed").string() + " --jobs 2 --resume",
                             d);
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK_THAT(resumed.err, Catch::Contains(fmt::format("resumed with {} of 12 runs", kept)) ||
                              Catch::Contains(fmt::format("resumed with {} of 12 runs", kept + 1)));
  for (const char* f : kOutputs) {
    INFO(f);
    CHECK(slurp(d / "whole" / f) == slurp(d / "killed" / f));
  }
}

TEST_CASE("over 3 MPI ranks the outputs are those of one process, byte for byte",
          "[campaign][cli][mpi]") {
  const std::string mpiexec = ARS_MPIEXEC;
  if (mpiexec.empty()) {
    WARN("built without MPI: the MPI campaign is not tested");
    return;
  }
  const fs::path d = fresh("mpi");
  write_campaign(d / "c.yaml");
  const Result one = run(kArs + " campaign " + (d / "c.yaml").string() + " --out " +
                             (d / "one").string() + " --jobs 1",
                         d);
  INFO(one.err);
  REQUIRE(one.status == 0);
  CHECK_THAT(one.out, Catch::Contains("on 1 rank(s) x 1 thread(s)"));
  const Result three =
      run(mpiexec + " --oversubscribe --allow-run-as-root -np 3 " + kArs + " campaign " +
              (d / "c.yaml").string() + " --out " + (d / "three").string() + " --jobs 1",
          d);
  INFO(three.err);
  REQUIRE(three.status == 0);
  CHECK_THAT(three.out, Catch::Contains("on 3 rank(s) x 1 thread(s)"));
  for (const char* f : kOutputs) {
    INFO(f);
    CHECK(slurp(d / "one" / f) == slurp(d / "three" / f));
  }
}

TEST_CASE("the tuner's cost evaluations over 3 MPI ranks give the one-process tuning bit for bit",
          "[campaign][cli][mpi][tune]") {
  const std::string mpiexec = ARS_MPIEXEC;
  if (mpiexec.empty()) {
    WARN("built without MPI: the MPI tuning is not tested");
    return;
  }
  const fs::path d = fresh("tune_mpi");
  // The short Fig. 3 job, two Ipopt iterations of a forward stencil. The paper's gains break
  // the inner loop's condition and two iterations do not restore it (exit 3): off for this test.
  const std::string job =
      ars::test::write_short_fig3_job(d,
                                      "inner_stability: {enabled: false}\n"
                                      "ipopt: {max_iter: 2, print_level: 0}\n"
                                      "gradient: {scheme: forward, threads: 1}\n")
          .string();
  const Result one = run(kArs + " tune " + job + " --out " + (d / "one").string() + " --quiet", d);
  INFO(one.err);
  REQUIRE(one.status == 0);
  CHECK(one.out.empty());  // --quiet: nothing but errors and warnings
  CHECK(one.err.empty());
  const Result three = run(mpiexec + " --oversubscribe --allow-run-as-root -np 3 " + kArs +
                               " tune " + job + " --out " + (d / "three").string() + " --quiet",
                           d);
  INFO(three.err);
  REQUIRE(three.status == 0);
  CHECK(slurp(d / "one" / "gains.yaml") == slurp(d / "three" / "gains.yaml"));
  // history.csv: every column but the wall time is the same.
  auto without_wall = [](const std::string& csv) {
    std::istringstream in(csv);
    std::string line, out;
    int wall = -1;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
      if (wall < 0) wall = static_cast<int>(std::find(f.begin(), f.end(), "wall_s") - f.begin());
      for (size_t i = 0; i < f.size(); ++i)
        if (static_cast<int>(i) != wall) out += f[i] + ",";
      out += "\n";
    }
    return out;
  };
  const std::string h1 = without_wall(slurp(d / "one" / "history.csv"));
  CHECK(h1.find("\n") != std::string::npos);
  CHECK(h1 == without_wall(slurp(d / "three" / "history.csv")));
}

// The pid of rank `rank` of the ars processes writing into `out` (from /proc), or -1.
pid_t rank_pid(int rank, const std::string& out) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = slurp(e.path() / "cmdline"), env = slurp(e.path() / "environ");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    std::replace(env.begin(), env.end(), '\0', '\n');
    if (cmdline.rfind(kArs + " campaign", 0) == 0 && cmdline.find(out) != std::string::npos &&
        ("\n" + env).find("\nOMPI_COMM_WORLD_RANK=" + std::to_string(rank) + "\n") !=
            std::string::npos)
      return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

TEST_CASE(
    "a rank killed under MPI loses only runs in flight, and the resume names the missing runs",
    "[campaign][cli][mpi]") {
  const std::string mpiexec = ARS_MPIEXEC;
  if (mpiexec.empty()) {
    WARN("built without MPI: a dying rank is not tested");
    return;
  }
  const fs::path d = fresh("mpi_kill");
  write_campaign(d / "c.yaml", 12);  // 24 runs
  const Result whole = run(kArs + " campaign " + (d / "c.yaml").string() + " --out " +
                               (d / "whole").string() + " --jobs 2 --quiet",
                           d);
  INFO(whole.err);
  REQUIRE(whole.status == 0);

  const std::string out = (d / "killed").string();
  const pid_t launcher = fork();
  REQUIRE(launcher >= 0);
  if (launcher == 0) {
    const std::string cmd = mpiexec + " --oversubscribe --allow-run-as-root -np 3 " + kArs +
                            " campaign " + (d / "c.yaml").string() + " --out " + out +
                            " --jobs 1 --quiet > " + (d / "mpi.out").string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (journal_runs(d / "killed" / "journal.tsv") < 3 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const pid_t victim = rank_pid(1, out);
  REQUIRE(victim > 0);
  const long at_kill = journal_runs(d / "killed" / "journal.tsv");
  kill(victim, SIGKILL);
  int status = 0;
  waitpid(launcher, &status, 0);
  INFO(slurp(d / "mpi.out"));
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) != 0);  // the job failed
  const long kept = journal_runs(d / "killed" / "journal.tsv");
  CHECK(kept >= at_kill);                             // nothing that was in the journal is lost
  CHECK(!fs::exists(d / "killed" / "summary.json"));  // no statistics from part of the runs

  const Result resumed = run(
      kArs + " campaign " + (d / "c.yaml").string() + " --out " + out + " --jobs 2 --resume", d);
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK_THAT(resumed.err, Catch::Contains(fmt::format("resuming: {} of 24 runs in", kept)));
  if (kept < 24) CHECK_THAT(resumed.err, Catch::Contains("; missing runs "));
  for (const char* f : kOutputs) {
    INFO(f);
    CHECK(slurp(d / "whole" / f) == slurp(d / "killed" / f));
  }
}

TEST_CASE("a build without MPI started as several processes refuses with one line, writing nothing",
          "[campaign][cli][mpi]") {
  // What mpirun -np 2 or srun -n 2 set in each process they start. A build with MPI goes on
  // (MPI_Init then finds no launcher behind the variable, so only the check is run here); a
  // build without MPI must not let two processes each run the whole campaign into one folder.
  const fs::path d = fresh("no_mpi");
  write_campaign(d / "c.yaml", 1);
  const Result r = run("OMPI_COMM_WORLD_SIZE=2 " + kArs + " campaign " + (d / "c.yaml").string() +
                           " --out " + (d / "out").string() + " --help",
                       d);
  const std::string mpiexec = ARS_MPIEXEC;
  if (!mpiexec.empty()) {
    INFO(r.err);
    CHECK(r.status == 0);  // --help: parsed before any MPI start
    WARN(
        "built with MPI: the refusal of a build without MPI is checked by that build "
        "(.ci/run builds one)");
    return;
  }
  const Result bad = run("OMPI_COMM_WORLD_SIZE=2 " + kArs + " campaign " + (d / "c.yaml").string() +
                             " --out " + (d / "out").string(),
                         d);
  INFO(bad.err);
  CHECK(bad.status == 2);
  CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  CHECK_THAT(bad.err, Catch::Matchers::Contains("this build has no MPI") &&
                          Catch::Matchers::Contains("started as one of 2 processes"));
  CHECK_FALSE(fs::exists(d / "out"));
  // One process with the same variable unset runs as usual.
  const Result good = run(
      kArs + " campaign " + (d / "c.yaml").string() + " --out " + (d / "out").string() + " --quiet",
      d);
  INFO(good.err);
  CHECK(good.status == 0);
  CHECK(fs::exists(d / "out" / "runs.csv"));
}
