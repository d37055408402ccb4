#include "hexflesh/solver/FrameWriter.h"

#include <utility>

#include "hexflesh/util/Log.h"

namespace hexflesh::solver {

FrameWriter::FrameWriter(SimulationOutput& output, bool inThread, std::size_t queued)
    : output_(output), capacity_(queued < 1 ? 1 : queued) {
  if (inThread) thread_ = std::thread([this] { writeFrames(); });
}

FrameWriter::~FrameWriter() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    frames_.clear();
  }
  changed_.notify_all();
  thread_.join();
}

void FrameWriter::push(Frame frame) {
  if (!thread_.joinable()) {
    write(frame);
    return;
  }
  const Stopwatch waiting;
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return error_ || frames_.size() < capacity_; });
  times_.waited += waiting.seconds();
  if (error_) std::rethrow_exception(error_);
  frames_.push_back(std::move(frame));
  changed_.notify_all();
}

void FrameWriter::finish() {
  if (!thread_.joinable()) return;
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return error_ || (frames_.empty() && !writing_); });
  if (error_) std::rethrow_exception(error_);
}

void FrameWriter::write(Frame& frame) {
  if (frame.pending) {
    // The last frame's arrays take this one's values: no fresh pages to fault in for every frame.
    frame.diagnostics = std::move(recycled_);
    frame.displacement = std::move(recycledDisplacement_);
  }
  const Stopwatch receiving;
  frame.complete();
  times_.receiving += receiving.seconds();
  const Stopwatch writing;
  output_.writeFrame(frame);
  times_.writing += writing.seconds();
  ++times_.frames;
  lastMaxDisplacement_ = frame.maxDisplacement;
  recycled_ = std::move(frame.diagnostics);
  recycledDisplacement_ = std::move(frame.displacement);
}

void FrameWriter::writeFrames() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || !frames_.empty(); });
    if (stopping_) return;
    Frame frame = std::move(frames_.front());
    frames_.pop_front();
    writing_ = true;
    lock.unlock();
    std::exception_ptr failure;
    try {
      write(frame);
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    writing_ = false;
    if (failure && !error_) error_ = failure;
    changed_.notify_all();
    if (error_) return;
  }
}

}  // namespace hexflesh::solver
