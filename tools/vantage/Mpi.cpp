// The MPI cluster (Mpi.h). Rank 0 deals chunks on demand — two at a time to each other rank, so
// that none waits for its next while rank 0 computes one of its own — and gathers the results in
// chunk order. The other ranks serve until rank 0 releases them. No MPI call is made from two
// threads: rank 0 deals between its own chunks, and every wait is a test-and-sleep loop, so
// that a waiting process leaves its cores to the computing ones.
#include "Mpi.h"

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <algorithm>

#ifdef VANTAGE_HAVE_MPI
#include <mpi.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#endif

namespace vantage::app {

#ifndef VANTAGE_HAVE_MPI

std::shared_ptr<planning::Cluster> openCluster(int&, char**&) { return nullptr; }
int closeCluster(planning::Cluster&, int code) { return code; }

#else

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kTask = 1, kDone = 2, kResult = 3, kCommon = 4;

// A process an MPI launcher started: its variables say so (Open MPI, PMIx, PMI-2 / Slurm).
bool launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (const char* s = std::getenv(v); s && *s) return true;
  return false;
}

struct Peer {
  int pid = 0;
  char host[64] = {};
};

// A wait between tests of what has come: 50 µs, doubling while nothing comes, up to `cap`, so
// that a waiting rank costs its host's computing ranks next to nothing.
class Backoff {
 public:
  explicit Backoff(std::chrono::microseconds cap) : cap_(cap) {}
  void wait() {
    std::this_thread::sleep_for(next_);
    next_ = std::min(cap_, 2 * next_);
  }
  void reset() { next_ = std::chrono::microseconds(50); }

 private:
  std::chrono::microseconds cap_, next_{50};
};

// Whether a process of this host has ended (gone, or a zombie its launcher has not reaped yet).
bool ended(int pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return true;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

// Messages on their way (MPI_Isend), each kept until MPI has sent it.
class Outbox {
 public:
  void send(std::string bytes, int to, int tag) {
    pending_.push_back(Message{std::move(bytes), MPI_REQUEST_NULL});
    Message& m = pending_.back();
    MPI_Isend(m.bytes.data(), static_cast<int>(m.bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &m.request);
  }
  /// Lets go of the messages sent so far, without waiting.
  void settle() {
    while (!pending_.empty()) {
      int sent = 0;
      MPI_Test(&pending_.front().request, &sent, MPI_STATUS_IGNORE);
      if (!sent) break;
      pending_.pop_front();
    }
  }
  /// Waits until every message is sent.
  void finish() {
    while (!pending_.empty()) {
      MPI_Wait(&pending_.front().request, MPI_STATUS_IGNORE);
      pending_.pop_front();
    }
  }

 private:
  struct Message {
    std::string bytes;
    MPI_Request request;
  };
  std::deque<Message> pending_;
};

// VANTAGE_TEST_RANK_FAILS=RANK@CHUNK[:error] (docs/robustness.md, "Test hooks"): that rank, on
// receiving its CHUNK-th chunk (from 1), kills itself (SIGKILL), or with :error fails the chunk.
struct FailureHook {
  int rank = -1;
  std::size_t chunk = 0;
  bool kill = true;
};

FailureHook failureHook() {
  FailureHook hook;
  const char* env = std::getenv("VANTAGE_TEST_RANK_FAILS");
  if (!env || !*env) return hook;
  const std::string text = env;
  char* end = nullptr;
  const long rank = std::strtol(text.c_str(), &end, 10);
  const unsigned long long chunk = *end == '@' ? std::strtoull(end + 1, &end, 10) : 0;
  const std::string mode = end;
  if (rank < 0 || chunk == 0 || (mode != "" && mode != ":error" && mode != ":kill"))
    throw Error(ErrorKind::Usage, "VANTAGE_TEST_RANK_FAILS='" + text + "': expected RANK@CHUNK, RANK@CHUNK:kill or RANK@CHUNK:error");
  hook.rank = static_cast<int>(rank);
  hook.chunk = static_cast<std::size_t>(chunk);
  hook.kill = mode != ":error";
  return hook;
}

class MpiCluster final : public planning::Cluster {
 public:
  MpiCluster() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    Peer me;
    me.pid = static_cast<int>(::getpid());
    int length = 0;
    char name[MPI_MAX_PROCESSOR_NAME];
    MPI_Get_processor_name(name, &length);
    std::memcpy(me.host, name, static_cast<std::size_t>(std::min<int>(length, static_cast<int>(sizeof me.host) - 1)));
    peers_.resize(static_cast<std::size_t>(size_));
    MPI_Allgather(&me, sizeof(Peer), MPI_BYTE, peers_.data(), sizeof(Peer), MPI_BYTE, MPI_COMM_WORLD);
    busy_.assign(peers_.size(), 0.0);
    hook_ = failureHook();
  }

  int rank() const override { return rank_; }
  int ranks() const override { return size_; }
  std::vector<double> busySeconds() const override { return busy_; }
  std::vector<std::size_t> chunksComputed() const override {
    std::vector<std::size_t> all(peers_.size(), 0);
    for (const auto& [task, byRank] : byTask_)
      for (std::size_t r = 0; r < byRank.size(); ++r) all[r] += byRank[r];
    return all;
  }
  std::map<std::string, std::vector<std::size_t>> chunksByTask() const override { return byTask_; }
  bool clean() const { return !dirty_; }

  void deal(const std::string& task, const std::string& stage, const std::string& common,
            const std::vector<std::string>& payloads,
            const std::vector<std::size_t>& weights,
            const std::function<std::string(const std::string&)>& local,
            const std::function<void(std::size_t, const std::string&)>& accept,
            const std::function<std::string(std::size_t)>& describe, const Termination& stop,
            ProgressReporter& progress) override {
    const std::size_t n = payloads.size();
    std::size_t total = 0;
    for (std::size_t w : weights) total += w;
    struct Shown {
      ProgressReporter& progress;
      ~Shown() { progress.end(); }
    };
    progress.begin(stage, total);
    const Shown shown{progress};
    std::vector<std::deque<std::size_t>> held(peers_.size());
    std::map<std::size_t, std::string> finished;
    Outbox sending;
    std::size_t next = 0, accepted = 0, advanced = 0;
    auto lastCheck = Clock::now();
    Backoff idle(std::chrono::milliseconds(1));
    dirty_ = true;  // until every chunk is back
    auto& byTask = byTask_[task];
    byTask.resize(peers_.size(), 0);
    // The deal's common part ahead of every chunk (MPI keeps the order of one sender's messages).
    for (std::size_t w = 1; w < peers_.size() && n > 0; ++w) sending.send(task + '\0' + common, static_cast<int>(w), kCommon);
    auto heldText = [&](std::size_t w) {
      std::string s;
      for (std::size_t k : held[w]) s += (s.empty() ? "" : "; ") + describe(k);
      return s;
    };
    auto checkPeers = [&] {
      for (std::size_t w = 1; w < peers_.size(); ++w)
        if (!held[w].empty() && std::strcmp(peers_[w].host, peers_[0].host) == 0 && ended(peers_[w].pid))
          throw planning::RankFailure(static_cast<int>(w), "rank " + std::to_string(w) + " (pid " + std::to_string(peers_[w].pid) +
                                                               " on " + peers_[w].host + ") ended while it held " + heldText(w));
    };
    while (accepted < n) {
      // Each other rank holds two chunks while more are left than one for every rank, else one.
      for (std::size_t w = 1; w < peers_.size(); ++w)
        while (next < n && held[w].size() < (n - next > peers_.size() ? 2u : 1u)) {
          sending.send(task + '\0' + payloads[next], static_cast<int>(w), kTask);
          held[w].push_back(next++);
        }
      sending.settle();
      // Every result that has come.
      for (;;) {
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, kResult, MPI_COMM_WORLD, &flag, &status);
        if (!flag) break;
        const std::size_t w = static_cast<std::size_t>(status.MPI_SOURCE);
        std::string bytes = receive(status);
        if (held[w].empty()) throw planning::RankFailure(static_cast<int>(w), "rank " + std::to_string(w) + " sent a result it was not asked for");
        const std::size_t k = held[w].front();
        held[w].pop_front();
        Result r = parse(bytes);
        busy_[w] += r.seconds;
        if (!r.ok)
          throw planning::RankFailure(static_cast<int>(w),
                                      "rank " + std::to_string(w) + " failed on " + describe(k) + ": " + r.bytes);
        ++byTask[w];
        finished.emplace(k, std::move(r.bytes));
        idle.reset();
      }
      for (auto it = finished.find(accepted); it != finished.end(); it = finished.find(accepted)) {
        if (accepted > 0 && stop()) break;  // stopped: the chunks accepted so far are the run's
        accept(accepted, it->second);
        advanced += weights[accepted];
        finished.erase(it);
        ++accepted;
        progress.advance(advanced);
      }
      if (accepted == n) break;
      if (stop()) {
        checkPeers();  // a rank's end is why the launcher stopped this one
        throw InterruptedError("the computation was stopped while the ranks computed " + task);
      }
      if (Clock::now() - lastCheck > std::chrono::milliseconds(100)) {
        checkPeers();
        lastCheck = Clock::now();
      }
      if (next < n) {
        const std::size_t k = next++;
        const auto t0 = Clock::now();
        std::string result;
        try {
          result = local(payloads[k]);
        } catch (const InterruptedError&) {
          checkPeers();
          throw;
        }
        busy_[0] += std::chrono::duration<double>(Clock::now() - t0).count();
        ++byTask[0];
        finished.emplace(k, std::move(result));
      } else {
        idle.wait();
      }
    }
    sending.finish();
    dirty_ = false;
  }

  void serve(const planning::TaskHandler& handler) override {
    Outbox sending;
    std::size_t received = 0;
    std::map<std::string, std::string> commons;  // the last deal's common part, by task
    Backoff idle(std::chrono::milliseconds(5));
    for (;;) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) {
        sending.settle();
        idle.wait();
        continue;
      }
      idle.reset();
      std::string bytes = receive(status);
      if (status.MPI_TAG == kDone) break;
      const auto zero = bytes.find('\0');
      const std::string task = bytes.substr(0, zero), payload = zero == std::string::npos ? std::string() : bytes.substr(zero + 1);
      if (status.MPI_TAG == kCommon) {
        commons[task] = payload;
        continue;
      }
      ++received;
      const auto t0 = Clock::now();
      std::string out;
      bool ok = true;
      try {
        if (hook_.rank == rank_ && hook_.chunk == received) {
          if (hook_.kill) ::raise(SIGKILL);
          throw Error(ErrorKind::Runtime, "failed as VANTAGE_TEST_RANK_FAILS asked");
        }
        out = handler(task, commons[task], payload);
      } catch (const std::bad_alloc&) {
        ok = false;
        out = "out of memory";
      } catch (const std::exception& e) {
        ok = false;
        out = e.what();
      }
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      busy_[static_cast<std::size_t>(rank_)] += seconds;
      std::string message(sizeof(double) + 1, '\0');
      std::memcpy(message.data(), &seconds, sizeof(double));
      message[sizeof(double)] = ok ? 1 : 0;
      message += out;
      sending.send(std::move(message), 0, kResult);
    }
    sending.finish();
  }

  void release() {
    for (int w = 1; w < size_; ++w) MPI_Send(nullptr, 0, MPI_BYTE, w, kDone, MPI_COMM_WORLD);
  }

 private:
  struct Result {
    double seconds = 0;
    bool ok = false;
    std::string bytes;
  };

  static std::string receive(MPI_Status& status) {
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    std::string bytes(static_cast<std::size_t>(count), '\0');
    MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return bytes;
  }

  static Result parse(const std::string& bytes) {
    Result r;
    if (bytes.size() < sizeof(double) + 1) {
      r.bytes = "a malformed result message";
      return r;
    }
    std::memcpy(&r.seconds, bytes.data(), sizeof(double));
    r.ok = bytes[sizeof(double)] == 1;
    r.bytes.assign(bytes, sizeof(double) + 1);
    return r;
  }

  int rank_ = 0, size_ = 1;
  std::vector<Peer> peers_;
  std::vector<double> busy_;
  std::map<std::string, std::vector<std::size_t>> byTask_;  ///< chunks computed, by task and rank
  bool dirty_ = false;
  FailureHook hook_;
};

}  // namespace

std::shared_ptr<planning::Cluster> openCluster(int& argc, char**& argv) {
  if (!launched()) return nullptr;
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw Error(ErrorKind::Runtime, "MPI could not be initialised");
  return std::make_shared<MpiCluster>();
}

int closeCluster(planning::Cluster& cluster, int code) {
  auto& mpi = static_cast<MpiCluster&>(cluster);
  if (mpi.rank() == 0 && !mpi.clean()) {
    // Chunks still out, or a rank gone: the others cannot be released in order.
    MPI_Abort(MPI_COMM_WORLD, code == 0 ? 1 : code);
    return code;
  }
  if (mpi.rank() == 0) mpi.release();
  MPI_Finalize();
  return code;
}

#endif

}  // namespace vantage::app
