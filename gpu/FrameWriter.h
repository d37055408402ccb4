#pragma once
// A run's frames written on threads of their own, so that the solver steps on while a frame is
// formatted and written (docs/solver.md, "Outputs"). Two stages: one thread receives a frame's
// diagnostics and prepares it (compresses its sim.h5 rows, deforms its bound surfaces), the other
// stores the prepared frames in the order they came; so a frame is compressed while the one before
// it is written, and the files are the bytes that writing them in line gives.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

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
  /// (each holds the frame's copies of the model's state and diagnostics), and one prepared frame waits
  /// to be stored. `inThreads` false writes each frame in `push`.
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
  void prepareFrames();
  void storeFrames();
  PreparedFrame prepare(Frame& frame);
  void store(const PreparedFrame& frame);
  /// Runs `work`; a failure stops both threads and is rethrown by push() and finish().
  template <typename Work>
  void recordingFailure(std::unique_lock<std::mutex>& lock, Work&& work);

  SimulationOutput& output_;
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Frame> frames_;
  std::deque<PreparedFrame> prepared_;
  bool preparing_ = false, storing_ = false, stopping_ = false;
  double lastMaxDisplacement_ = 0;
  FrameWriterTimes times_;
  DiagnosticArrays recycled_;  ///< a prepared frame's arrays, filled again by the next
  std::vector<Vec4> recycledDisplacement_;
  std::exception_ptr error_;
  std::thread preparer_, storer_;
};

}  // namespace hexflesh::solver
