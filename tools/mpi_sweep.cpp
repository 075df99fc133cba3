// tools/mpi_sweep.cpp: `uavsim sweep` over the ranks of an MPI job (tools/sweep_ranks.h); linked
// into uavsim-mpi alone.
//
// Rank r of P runs the sweep's runs k = r, r + P, r + 2P, ... (sim/sweep.h: run k depends only on
// the scene, the sweep seed and k, so the split cannot change a result). Each rank then sends its
// runs, as exact binary records (sim/sweep_wire.h), to rank 0, which merges them by index and
// writes sweep.json and sweep.csv exactly as a one-process sweep would. Only the main thread
// calls MPI (MPI_THREAD_FUNNELED); the runs of a rank use threads as usual (--jobs per rank).
//
// Interrupts: mpirun and srun pass SIGINT/SIGTERM on to the ranks, which stop their runs; the
// ranks then agree (one allreduce) that the sweep was interrupted and nothing is gathered or
// written: a sweep on many machines is all or nothing.
#include "tools/sweep_ranks.h"

#define OMPI_SKIP_MPICXX 1  // the C interface only (no libmpi_cxx)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/errors.h"
#include "sim/parallel.h"
#include "sim/sweep_wire.h"

namespace uavsim::cli {

namespace {

constexpr int kTagSize = 1, kTagBytes = 2;
constexpr std::size_t kChunk = 1u << 30;  // MPI counts are int: large buffers go in pieces

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

void broadcast_string(std::string& s, int root) {
  std::uint64_t n = s.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD), "MPI_Bcast");
  s.resize(n);
  if (n) check(MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD), "MPI_Bcast");
}

void send_bytes(const std::string& b, int to) {
  const std::uint64_t n = b.size();
  check(MPI_Send(&n, 1, MPI_UINT64_T, to, kTagSize, MPI_COMM_WORLD), "MPI_Send");
  for (std::size_t off = 0; off < b.size(); off += kChunk) {
    const int len = static_cast<int>(std::min(kChunk, b.size() - off));
    check(MPI_Send(b.data() + off, len, MPI_CHAR, to, kTagBytes, MPI_COMM_WORLD), "MPI_Send");
  }
}

std::string recv_bytes(int from) {
  std::uint64_t n = 0;
  check(MPI_Recv(&n, 1, MPI_UINT64_T, from, kTagSize, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  std::string b(n, '\0');
  for (std::size_t off = 0; off < b.size(); off += kChunk) {
    const int len = static_cast<int>(std::min(kChunk, b.size() - off));
    check(MPI_Recv(b.data() + off, len, MPI_CHAR, from, kTagBytes, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          "MPI_Recv");
  }
  return b;
}

int allreduce_max(int v) {
  int out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}

class MpiSweepRanks final : public SweepRanks {
 public:
  MpiSweepRanks() {
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // ranks sharing this machine share its cores
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &local_size_);
    MPI_Comm_free(&local);
  }
  ~MpiSweepRanks() override { MPI_Finalize(); }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  bool distributed() const override { return true; }
  int default_jobs() const override { return std::max(1, hardware_threads() / local_size_); }

  bool agree(const std::function<void()>& checks) override {
    std::exception_ptr error;
    std::string message;
    try {
      checks();
    } catch (const std::exception& e) {
      error = std::current_exception();
      message = e.what();
    } catch (...) {
      error = std::current_exception();
      message = "unknown error";
    }
    if (!allreduce_max(error ? 1 : 0)) return true;
    // print each distinct error once: rank 0's, and any other rank's that differs from it
    std::string root_message = message;
    broadcast_string(root_message, 0);
    if (error && (rank_ == 0 || message != root_message)) std::rethrow_exception(error);
    return false;
  }

  SweepResult run(const Scene& base, int runs, std::uint64_t sweep_seed, int jobs,
                  const std::atomic<bool>* stop, const SweepProgressFn& progress,
                  int threads, const SweepRunFn& on_run) override {
    SweepResult mine = run_sweep_share(base, runs, sweep_seed, jobs, SweepShare{rank_, size_},
                                       stop, progress, threads, on_run);
    if (allreduce_max(mine.interrupted || (stop && stop->load()) ? 1 : 0)) {
      SweepResult none;  // all or nothing
      none.scene_name = mine.scene_name;
      none.sweep_seed = sweep_seed;
      none.runs_requested = runs;
      none.interrupted = true;
      return none;
    }
    if (rank_ != 0) {
      send_bytes(encode_sweep_runs(mine.runs), 0);
      return mine;
    }
    std::vector<SweepResult> shares;
    shares.push_back(std::move(mine));
    for (int r = 1; r < size_; ++r) {
      SweepResult s;
      s.scene_name = shares.front().scene_name;
      s.sweep_seed = sweep_seed;
      s.runs_requested = runs;
      s.runs = decode_sweep_runs(recv_bytes(r));
      shares.push_back(std::move(s));
    }
    return merge_sweep_shares(std::move(shares));
  }

  int root_only(const std::function<int()>& fn) override {
    int code = 0;
    std::exception_ptr error;
    if (rank_ == 0) {
      try {
        code = fn();
      } catch (const InputError&) {
        error = std::current_exception();
        code = 2;
      } catch (...) {
        error = std::current_exception();
        code = 1;
      }
    }
    check(MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
    if (error) std::rethrow_exception(error);
    return code;
  }

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

std::unique_ptr<SweepRanks> make_mpi() { return std::make_unique<MpiSweepRanks>(); }

}  // namespace

void install_mpi_sweep() { set_mpi_sweep_ranks(&make_mpi); }

}  // namespace uavsim::cli

