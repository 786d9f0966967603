#pragma once
// The study's tasks on MPI ranks (built where CMake finds MPI; docs/oil-sand.md, "On MPI
// ranks"). Rank 0 holds the Schedule and hands out tasks as ranks ask for them, so that uneven
// task times balance: a manager on its main thread, beside runner threads of its own. Every
// rank's main thread only talks MPI (MPI_THREAD_FUNNELED); its runner threads run the tasks.
// Samples pass from the rank that prepares them to those that test them through the saved
// sample files: the output folder must be one folder for every rank (one node, or a shared
// file system). A task that fails is named with its rank; a rank that stops answering (killed
// under mpirun --enable-recovery) is named with the tasks it held; a run that mpirun ends
// because a rank died reports, from rank 0, the tasks that did not finish.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <mpi.h>

#include "tasks.hpp"

namespace flagship::mpi {

/// MPI for the program's lifetime: initialised first, finalised last (unless aborted).
class Session {
public:
    Session(int& argc, char**& argv) {
        int provided = 0;
        MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
        MPI_Comm node;
        MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
        MPI_Comm_size(node, &ranks_on_node);
        MPI_Comm_free(&node);
        if (provided < MPI_THREAD_FUNNELED && size > 1) {
            if (rank == 0)
                std::cerr << "oil_sand_cyclic: this MPI does not allow threads beside MPI calls "
                             "(MPI_THREAD_FUNNELED)\n";
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
    }
    ~Session() { MPI_Finalize(); }
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    int rank = 0, size = 1, ranks_on_node = 1;
};

enum Tag : int { request = 1, task = 2, result = 3, heartbeat = 4, stop = 5 };

inline void send(const std::string& bytes, int to, Tag tag) {
    MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}
/// A message that has arrived, if any: its source, tag and bytes.
struct Message {
    int source = -1, tag = 0;
    std::string bytes;
};
inline std::optional<Message> poll() {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return std::nullopt;
    int n = 0;
    MPI_Get_count(&st, MPI_BYTE, &n);
    Message m{st.MPI_SOURCE, st.MPI_TAG, std::string(std::size_t(n), '\0')};
    MPI_Recv(m.bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    return m;
}

inline std::string encode(std::size_t task, const TaskOutcome& o) {
    return pack({std::to_string(task), o.ok ? "1" : "0", std::to_string(o.exit_code), o.error,
                 std::to_string(o.rank), pack(o.fields)});
}
inline std::pair<std::size_t, TaskOutcome> decode(const std::string& bytes) {
    const auto p = unpack(bytes);
    require(p.size() == 6, "a task outcome message has 6 parts");
    TaskOutcome o;
    o.ok = p[1] == "1";
    o.exit_code = std::stoi(p[2]);
    o.error = p[3];
    o.rank = std::stoi(p[4]);
    o.fields = unpack(p[5]);
    return {std::size_t(std::stoull(p[0])), std::move(o)};
}

/// Set by SIGTERM or SIGINT on rank 0: mpirun ends every rank so when one of them dies.
inline volatile std::sig_atomic_t stop_signal = 0;
extern "C" inline void on_stop_signal(int s) {
    stop_signal = s;
}

/// What a worker rank's runner threads and its main thread share.
class RemoteFeed final : public TaskFeed {
public:
    std::optional<std::size_t> next() override {
        std::unique_lock lock(mutex);
        ++waiting;
        changed.wait(lock, [&] { return !assigned.empty() || stopped; });
        --waiting;
        if (assigned.empty()) return std::nullopt;
        const std::size_t t = assigned.front();
        assigned.pop_front();
        return t;
    }
    void done(std::size_t task, TaskOutcome outcome) override {
        std::lock_guard lock(mutex);
        outbox.emplace_back(task, std::move(outcome));
    }

    std::mutex mutex;
    std::condition_variable changed;
    int waiting = 0;   ///< runner threads waiting in next()
    int requested = 0; ///< tasks asked of rank 0 and not yet given
    std::deque<std::size_t> assigned;
    std::deque<std::pair<std::size_t, TaskOutcome>> outbox;
    bool stopped = false;
};

using Clock = std::chrono::steady_clock;
constexpr auto poll_pause = std::chrono::milliseconds(2);
constexpr auto heartbeat_every = std::chrono::seconds(1);

/// A worker rank: asks rank 0 for a task whenever a runner thread is free, runs it, sends the
/// outcome back, until rank 0 says stop. Returns what handing out tasks cost it: the mean time
/// from asking to getting a task, less the time rank 0 held the ask for want of a ready task
/// (a test waiting for its sample), in seconds; and how many tasks it got.
template <class Run>
std::pair<double, std::size_t> work(int slots, Run&& run) {
    RemoteFeed feed;
    std::atomic<bool> finished = false;
    std::thread runners([&] {
        run_slots(feed, slots, run);
        finished = true;
    });
    auto last_beat = Clock::now();
    std::deque<Clock::time_point> asked; // when each unanswered ask was sent
    double handout = 0.0;
    std::size_t tasks = 0;
    while (!finished) {
        std::vector<std::string> results;
        int asks = 0;
        {
            std::lock_guard lock(feed.mutex);
            for (auto& [task, outcome] : feed.outbox) results.push_back(encode(task, outcome));
            feed.outbox.clear();
            if (!feed.stopped) {
                asks = feed.waiting - feed.requested - int(feed.assigned.size());
                if (asks > 0) feed.requested += asks;
            }
        }
        for (const std::string& r : results) send(r, 0, result);
        for (int k = 0; k < asks; ++k) {
            send({}, 0, request);
            asked.push_back(Clock::now());
        }
        if (Clock::now() - last_beat >= heartbeat_every) {
            send({}, 0, heartbeat);
            last_beat = Clock::now();
        }
        bool idle = results.empty() && asks <= 0;
        while (const auto m = poll()) {
            idle = false;
            std::lock_guard lock(feed.mutex);
            if (m->tag == task) {
                std::istringstream in(m->bytes);
                std::size_t t = 0;
                double held = 0.0;
                in >> t >> held;
                feed.assigned.push_back(t);
                --feed.requested;
                handout +=
                    std::chrono::duration<double>(Clock::now() - asked.front()).count() - held;
                asked.pop_front();
                ++tasks;
            } else if (m->tag == stop) {
                feed.stopped = true;
            }
            feed.changed.notify_all();
        }
        if (idle) std::this_thread::sleep_for(poll_pause);
    }
    runners.join();
    return {tasks ? handout / double(tasks) : 0.0, tasks};
}

/// Rank 0: hands the tasks of feed's Schedule to its own runner threads and to the other ranks
/// as they ask, gathers their outcomes, until every task has finished or been skipped. A rank
/// silent for `timeout` seconds while it holds tasks is given up: its tasks fail (exit 3).
/// Returns the ranks given up.
template <class Run>
std::vector<int> manage(const StudyRun& study, ScheduleFeed& feed, int size, int slots,
                        double timeout, Run&& run) {
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGINT, on_stop_signal);
    std::thread runners([&] { run_slots(feed, slots, run); });
    std::deque<std::pair<int, Clock::time_point>> asking; // ranks waiting for a task, one per ask
    std::map<std::size_t, int> held;                      // running task -> rank (not 0)
    std::vector<Clock::time_point> heard(std::size_t(size), Clock::now());
    std::vector<bool> lost(std::size_t(size), false);
    const auto report_stop = [&] {
        std::lock_guard lock(feed.mutex);
        const Schedule& s = feed.schedule();
        std::size_t done = 0;
        std::string missing;
        for (std::size_t t = 0; t < s.size(); ++t) {
            if (s.state(t) == Schedule::State::done) {
                ++done;
                continue;
            }
            const auto h = held.find(t);
            missing += "\n  " + study.label(study.tasks()[t]) +
                       (s.state(t) == Schedule::State::running
                            ? (h != held.end()
                                   ? viscodem::detail::concat(" (running on rank ", h->second, ")")
                                   : std::string(" (running on rank 0)"))
                            : std::string(" (not started)"));
        }
        std::cerr << "oil_sand_cyclic: rank 0 stopped by signal " << int(stop_signal)
                  << " (mpirun ends every rank when one dies; its message names that one) with "
                  << done << " of " << s.size() << " tasks done; not done:" << missing
                  << "\nno summary written; the finished tasks' files and the checkpoints are "
                     "kept: run again with --resume to go on\n"
                  << std::flush;
        std::_Exit(3);
    };
    while (true) {
        if (stop_signal) report_stop();
        bool idle = true;
        while (const auto m = poll()) {
            idle = false;
            heard[std::size_t(m->source)] = Clock::now();
            if (lost[std::size_t(m->source)]) continue;
            if (m->tag == request) {
                asking.emplace_back(m->source, Clock::now());
            } else if (m->tag == result) {
                auto [t, outcome] = decode(m->bytes);
                std::lock_guard lock(feed.mutex);
                const auto h = held.find(t);
                if (h == held.end() || h->second != m->source) continue; // given up already
                held.erase(h);
                feed.record(t, std::move(outcome));
                feed.changed.notify_all();
            }
        }
        {
            std::lock_guard lock(feed.mutex);
            Schedule& s = feed.schedule();
            while (!asking.empty()) {
                const auto [r, since] = asking.front();
                if (lost[std::size_t(r)]) {
                    asking.pop_front();
                    continue;
                }
                const auto t = s.take();
                if (!t) break;
                held[*t] = r;
                // The task, and how long the ask waited here: the rank tells the cost of
                // handing out from the time a task was there to take.
                send(viscodem::detail::concat(
                         *t, " ", std::chrono::duration<double>(Clock::now() - since).count()),
                     r, task);
                asking.pop_front();
                idle = false;
            }
            const auto now = Clock::now();
            for (int r = 1; r < size; ++r) {
                const double silent =
                    std::chrono::duration<double>(now - heard[std::size_t(r)]).count();
                if (lost[std::size_t(r)] || silent < timeout) continue;
                bool holds = false;
                for (const auto& [t, rank] : held) holds = holds || rank == r;
                if (!holds) continue;
                lost[std::size_t(r)] = true;
                for (auto it = held.begin(); it != held.end();) {
                    if (it->second != r) {
                        ++it;
                        continue;
                    }
                    TaskOutcome o;
                    o.exit_code = 3;
                    o.rank = r;
                    o.error =
                        viscodem::detail::concat("rank ", r, " stopped answering (no message for ",
                                                 int(silent), " s) while it ran this task");
                    feed.record(it->first, std::move(o));
                    it = held.erase(it);
                }
                std::cerr << "oil_sand_cyclic: rank " << r << " stopped answering for "
                          << int(silent) << " s: its tasks are given up\n";
                feed.changed.notify_all();
            }
            if (s.resolved()) break;
        }
        if (idle) std::this_thread::sleep_for(poll_pause);
    }
    runners.join();
    std::vector<int> given_up;
    for (int r = 1; r < size; ++r) {
        if (lost[std::size_t(r)])
            given_up.push_back(r);
        else
            send({}, r, stop);
    }
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGINT, SIG_DFL);
    return given_up;
}

/// Whether every rank got through `step` (reading the config, calibrating, ...): the lowest
/// rank that failed prints its message; all return its exit status (0: all went through).
template <class Step>
int together(const Session& s, Step&& step) {
    int code = 0;
    std::string message;
    try {
        step();
    } catch (const std::exception& e) {
        code = 1;
        message = e.what();
    }
    const int mine = code ? s.rank : s.size;
    int first = s.size;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == s.size) return 0;
    if (s.rank == first)
        std::cerr << "oil_sand_cyclic: "
                  << (first ? viscodem::detail::concat("rank ", first, ": ") : "") << message
                  << "\n";
    return 1;
}

} // namespace flagship::mpi
