#include "hexflesh/solver/FrameWriter.h"

#include <utility>

#include "hexflesh/util/Log.h"

namespace hexflesh::solver {

FrameWriter::FrameWriter(SimulationOutput& output, bool inThreads, std::size_t queued)
    : output_(output), capacity_(queued < 1 ? 1 : queued) {
  if (!inThreads) return;
  preparer_ = std::thread([this] { prepareFrames(); });
  storer_ = std::thread([this] { storeFrames(); });
}

FrameWriter::~FrameWriter() {
  if (!preparer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    frames_.clear();
    prepared_.clear();
  }
  changed_.notify_all();
  preparer_.join();
  storer_.join();
}

void FrameWriter::push(Frame frame) {
  if (!preparer_.joinable()) {
    store(prepare(frame));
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
  if (!preparer_.joinable()) return;
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return error_ || (frames_.empty() && prepared_.empty() && !preparing_ && !storing_); });
  if (error_) std::rethrow_exception(error_);
}

FrameWriter::PreparedFrame FrameWriter::prepare(Frame& frame) {
  if (frame.pending) {
    // The last frame's arrays take this one's values: no fresh pages to fault in for every frame.
    frame.diagnostics = std::move(recycled_);
    frame.displacement = std::move(recycledDisplacement_);
  }
  const Stopwatch receiving;
  frame.complete();
  times_.receiving += receiving.seconds();
  const Stopwatch preparing;
  PreparedFrame prepared = output_.prepareFrame(frame);
  times_.preparing += preparing.seconds();
  recycled_ = std::move(frame.diagnostics);
  recycledDisplacement_ = std::move(frame.displacement);
  return prepared;
}

void FrameWriter::store(const PreparedFrame& frame) {
  const Stopwatch storing;
  output_.storeFrame(frame);
  times_.storing += storing.seconds();
  lastMaxDisplacement_ = frame.maxDisplacement;
  ++times_.frames;
}

template <typename Work>
void FrameWriter::recordingFailure(std::unique_lock<std::mutex>& lock, Work&& work) {
  lock.unlock();
  std::exception_ptr failure;
  try {
    work();
  } catch (...) {
    failure = std::current_exception();
  }
  lock.lock();
  if (failure && !error_) error_ = failure;
}

void FrameWriter::prepareFrames() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // One prepared frame waits for the store at most: the next is prepared while it is stored.
    changed_.wait(lock, [&] { return stopping_ || error_ || (!frames_.empty() && prepared_.empty()); });
    if (stopping_ || error_) return;
    Frame frame = std::move(frames_.front());
    frames_.pop_front();
    preparing_ = true;
    changed_.notify_all();  // room in the queue for the solver
    recordingFailure(lock, [&] {
      PreparedFrame prepared = prepare(frame);
      const std::lock_guard<std::mutex> queue(mutex_);
      prepared_.push_back(std::move(prepared));
    });
    preparing_ = false;
    changed_.notify_all();
  }
}

void FrameWriter::storeFrames() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || error_ || !prepared_.empty(); });
    if (stopping_ || error_) return;
    PreparedFrame frame = std::move(prepared_.front());
    prepared_.pop_front();
    storing_ = true;
    changed_.notify_all();  // room for the next prepared frame
    recordingFailure(lock, [&] { store(frame); });
    storing_ = false;
    changed_.notify_all();
  }
}

}  // namespace hexflesh::solver
