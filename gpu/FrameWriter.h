#pragma once
// A run's frames written on threads of their own, so that the solver steps on while a frame is
// formatted and written (docs/solver.md, "Outputs"). Two stages: threads that each receive a frame's
// diagnostics and prepare it (compress its sim.h5 rows, deform its bound surfaces), two frames side by
// side, and one that stores the prepared frames in the order they came; so the files are the bytes
// that writing them in line gives.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "hexflesh/solver/SimulationOutput.h"

namespace hexflesh::solver {

/// Where a run's frames spent their time, seconds: whether the writer or the solver sets the pace.
struct FrameWriterTimes {
  std::size_t frames = 0;
  double receiving = 0;  ///< waiting for a frame's diagnostics to arrive and summing its energies
  double preparing = 0;  ///< SimulationOutput::prepareFrame: compressing, deforming the bound surfaces
  double storing = 0;    ///< SimulationOutput::storeFrame: sim.h5, the point caches, OBJ frames
  double waited = 0;     ///< the solver's thread, in push(), waiting for room in the queue
};

class FrameWriter {
 public:
  /// Writes into `output`, which must outlive the writer; at most `queued` frames wait to be prepared
  /// (each holds the frame's copies of the model's state and diagnostics), kPreparedAhead are being
  /// prepared or wait to be stored. `inThreads` false writes each frame in `push`.
  FrameWriter(SimulationOutput& output, bool inThreads, std::size_t queued = kDiagnosticsInFlight - 1);
  /// Stops the threads; frames not yet written are dropped (a run that failed before finish()).
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// Hands a frame over; waits while `queued` frames wait. Rethrows the error a frame failed with. A
  /// frame whose diagnostics are pending is completed (Frame::complete) where it is prepared.
  void push(Frame frame);
  /// Waits until every frame handed over is written; rethrows the first error.
  void finish();
  /// The largest displacement of the last frame written, mm (after finish()).
  double lastMaxDisplacement() const { return lastMaxDisplacement_; }
  /// After finish().
  const FrameWriterTimes& times() const { return times_; }

 private:
  using PreparedFrame = SimulationOutput::PreparedFrame;
  /// Frames prepared at once, or prepared and waiting for the store: on the H200 a skin-block frame took
  /// 1.8 ms to receive and 4.6 ms to prepare while the solver made the next in 4.9 ms.
  static constexpr std::size_t kPreparedAhead = 2;
  /// The preparing threads' arrays, a prepared frame's, filled again by the next it receives.
  struct Recycled {
    DiagnosticArrays diagnostics;
    std::vector<Vec4> displacement;
  };
  void prepareFrames();
  void storeFrames();
  PreparedFrame prepare(Frame& frame, Recycled& recycled, FrameWriterTimes& times);
  void store(const PreparedFrame& frame);
  /// Runs `work` with the lock released; a failure stops the threads and push() and finish() rethrow it.
  template <typename Work>
  void recordingFailure(std::unique_lock<std::mutex>& lock, Work&& work);

  SimulationOutput& output_;
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<std::int64_t, Frame>> frames_;  ///< by their place in the run
  std::map<std::int64_t, PreparedFrame> prepared_;
  std::int64_t pushed_ = 0, stored_ = 0;
  std::size_t preparing_ = 0;
  bool stopping_ = false;
  double lastMaxDisplacement_ = 0;
  FrameWriterTimes times_;
  Recycled inLine_;
  std::exception_ptr error_;
  std::vector<std::thread> preparers_;
  std::thread storer_;
};

}  // namespace hexflesh::solver
