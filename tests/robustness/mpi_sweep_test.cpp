// `mpirun -n P uavsim sweep ...` (tools/mpi_sweep.cpp): rank 0 writes a sweep.json and sweep.csv
// byte-identical to `uavsim sweep --jobs 1`, prints the same report, the other ranks print
// nothing; bad input stops every rank with exit 2 and one message; Ctrl-C on mpirun writes
// nothing. Skipped when mpirun is not installed (tools/setup-deps installs openmpi-bin).
#include <gtest/gtest.h>
#include <unistd.h>

#include "helpers.h"

namespace uavsim::test {
namespace {

const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

bool have_mpirun() { return std::system("command -v mpirun > /dev/null 2>&1") == 0; }

// mpirun as root needs --allow-run-as-root; --oversubscribe lets P exceed the cores
// In the sanitizer build the ranks run without LeakSanitizer: Open MPI does not free its own
// allocations at MPI_Finalize (ompi_op_base_op_select and friends, ~20 KB); ASan and UBSan stay
// on, and the sweep code the ranks share with `uavsim sweep` is leak-checked there. Outside that
// build ASAN_OPTIONS is read by nothing.
std::string mpirun(int ranks) {
  return "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
         "mpirun --allow-run-as-root --oversubscribe -n " + std::to_string(ranks) + " ";
}

TEST(MpiSweep, RanksGiveTheOneProcessSweepByteForByte) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not installed";
  TempDir tmp;
  // Figure 7 with the expectations 20 s can meet (with a failing run mpirun adds its own notice
  // on stderr; AFailedVariantGivesExitCodeOneOnEveryRank checks that case)
  nlohmann::json scene = read_scene_json(kFig7);
  scene["expect"] = {{"collisions", 0}, {"constraint_violations", 0}, {"min_separation_m", 100}};
  const fs::path file = tmp / "fig7_20s.json";
  write_text(file, scene.dump(1));
  const std::string args = " sweep -q " + quote(file) + " --runs 6 --duration 20 --seed 4 --out ";
  const CmdResult one = run_shell(kUavsim + args + quote(tmp / "one") + " --jobs 1 2>/dev/null");
  ASSERT_EQ(one.rc, 0) << one.out;
  const std::string json = read_text(tmp / "one/sweep.json"), csv = read_text(tmp / "one/sweep.csv");
  ASSERT_FALSE(json.empty());
  ASSERT_NE(json.find("\"index\": 5"), std::string::npos) << "all 6 runs";
  for (int p : {2, 3}) {
    SCOPED_TRACE(std::to_string(p) + " ranks");
    const fs::path dir = tmp / ("mpi" + std::to_string(p));
    // stdout of every rank, stderr apart: the other ranks must print nothing
    const CmdResult r =
        run_shell(mpirun(p) + kUavsim + args + quote(dir) + " 2>" + quote(tmp / "err.txt"));
    EXPECT_EQ(r.rc, 0) << r.out << read_text(tmp / "err.txt");
    EXPECT_EQ(read_text(dir / "sweep.json"), json);
    EXPECT_EQ(read_text(dir / "sweep.csv"), csv);
    // the same report, once (only rank 0 speaks), apart from the directory's name
    std::string want = one.out;
    for (std::size_t at; (at = want.find((tmp / "one").string())) != std::string::npos;)
      want.replace(at, (tmp / "one").string().size(), dir.string());
    EXPECT_EQ(r.out, want);
    EXPECT_EQ(read_text(tmp / "err.txt"), "") << "-q: no progress, and no other rank speaks";
    // rank 0 alone wrote, and left no temporaries
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 2u);
  }
}

TEST(MpiSweep, AFailedVariantGivesExitCodeOneOnEveryRank) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not installed";
  TempDir tmp;
  // 10 s of Figure 7: nobody assembles or arrives, so every variant fails its expect block
  const std::string args = " sweep -q " + quote(kFig7) + " --runs 3 --duration 10 --out ";
  const CmdResult one = run_shell(kUavsim + args + quote(tmp / "one") + " 2>/dev/null");
  const CmdResult two = run_shell(mpirun(2) + kUavsim + args + quote(tmp / "two") + " 2>/dev/null");
  EXPECT_EQ(one.rc, 1) << one.out;
  EXPECT_EQ(two.rc, 1) << two.out;
  EXPECT_EQ(read_text(tmp / "one/sweep.json"), read_text(tmp / "two/sweep.json"));
  EXPECT_NE(two.out.find("FAIL run 2"), std::string::npos) << two.out;
}

TEST(MpiSweep, BadInputStopsEveryRankWithOneMessage) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not installed";
  TempDir tmp;
  const CmdResult r = run_shell(mpirun(2) + kUavsim + " sweep " + quote(tmp / "missing.json") +
                            " --out " + quote(tmp / "o") + " 2>&1");
  EXPECT_EQ(r.rc, 2) << r.out;
  const std::string what = "missing.json";
  const auto first = r.out.find(what);
  ASSERT_NE(first, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("uavsim: error", r.out.find("uavsim: error") + 1), std::string::npos)
      << "the same error from both ranks is printed once:\n"
      << r.out;
  EXPECT_FALSE(fs::exists(tmp / "o"));
}

TEST(MpiSweep, InterruptWritesNothing) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not installed";
  TempDir tmp;
  // long runs, so the interrupt lands while they fly; mpirun passes it on to the ranks
  const std::string cmd = "sh -c '" + mpirun(2) + kUavsim + " sweep -q " + kFig7.string() +
                          " --runs 4 --duration 100000 --jobs 1 --out " + (tmp / "o").string() +
                          " >/dev/null 2>&1 & p=$!; sleep 4; kill -INT $p; wait $p; echo rc=$?'";
  const CmdResult r = run_shell(cmd);
  EXPECT_NE(r.out, "rc=0\n") << r.out;
  EXPECT_FALSE(fs::exists(tmp / "o/sweep.json"));
  EXPECT_FALSE(fs::exists(tmp / "o/sweep.csv"));
}

TEST(MpiSweep, OnlyUavsimMpiLinksMpi) {
  // uavsim must start on a machine without an MPI library: only its sibling links one
  if (std::system("command -v ldd > /dev/null 2>&1") != 0) GTEST_SKIP() << "no ldd";
  const fs::path sibling = fs::path(kUavsim).parent_path() / "uavsim-mpi";
  ASSERT_TRUE(fs::exists(sibling)) << sibling;
  const CmdResult plain = run_shell("ldd " + quote(kUavsim) + " 2>&1");
  const CmdResult mpi = run_shell("ldd " + quote(sibling) + " 2>&1");
  ASSERT_EQ(plain.rc, 0) << plain.out;
  ASSERT_EQ(mpi.rc, 0) << mpi.out;
  EXPECT_EQ(plain.out.find("libmpi"), std::string::npos) << plain.out;
  EXPECT_NE(mpi.out.find("libmpi"), std::string::npos) << "the check would see it:\n" << mpi.out;
}

TEST(MpiSweep, APlainRunNeverStartsMpi) {
  // a library whose MPI_Init and MPI_Init_thread exit with 42, preloaded over Open MPI's
  const std::string trap = std::string(UAVSIM_BINARY_DIR) + "/tests/libuavsim_mpi_init_trap.so";
  ASSERT_TRUE(fs::exists(trap)) << trap;
  TempDir tmp;
  const std::string args = " sweep -q " + quote(kFig7) + " --runs 1 --duration 2 --out ";
  // (the sanitizer build's ASan runtime must otherwise come first among the preloads)
  const std::string env =
      "env -u OMPI_COMM_WORLD_SIZE -u PMI_SIZE -u PMIX_RANK "
      "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0\" LD_PRELOAD=" +
      trap;
  const CmdResult plain = run_shell(env + " " + kUavsim + args + quote(tmp / "plain") + " 2>&1");
  EXPECT_LE(plain.rc, 1) << plain.out;  // 1: the 2 s variant fails its expect block
  EXPECT_TRUE(fs::exists(tmp / "plain/sweep.json"));
  // the trap works: under a launcher's variables the same command does start MPI
  for (const char* launcher : {"OMPI_COMM_WORLD_SIZE=1", "PMI_SIZE=1", "PMIX_RANK=0"}) {
    const CmdResult mpi =
        run_shell(env + " " + launcher + " " + kUavsim + args + quote(tmp / "mpi") + " 2>&1");
    EXPECT_EQ(mpi.rc, 42) << launcher << ": " << mpi.out;
  }
  EXPECT_FALSE(fs::exists(tmp / "mpi"));
}

}  // namespace
}  // namespace uavsim::test
