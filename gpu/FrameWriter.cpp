#include "hexflesh/solver/FrameWriter.h"

#include <optional>

#include "hexflesh/util/Log.h"

namespace hexflesh::solver {

FrameWriter::FrameWriter(SimulationOutput& output, bool inThreads, std::size_t queued)
    : output_(output), capacity_(queued < 1 ? 1 : queued) {
  if (!inThreads) return;
  for (std::size_t k = 0; k < kPreparedAhead; ++k) preparers_.emplace_back([this] { prepareFrames(); });
  storer_ = std::thread([this] { storeFrames(); });
}

FrameWriter::~FrameWriter() {
  if (!storer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    frames_.clear();
    prepared_.clear();
  }
  changed_.notify_all();
  for (auto& preparer : preparers_) preparer.join();
  storer_.join();
}

void FrameWriter::push(Frame frame) {
  if (!storer_.joinable()) {
    store(prepare(frame, inLine_, times_));
    return;
  }
  const Stopwatch waiting;
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return error_ || frames_.size() < capacity_; });
  times_.waited += waiting.seconds();
  if (error_) std::rethrow_exception(error_);
  frames_.emplace_back(pushed_++, std::move(frame));
  changed_.notify_all();
}

void FrameWriter::finish() {
  if (!storer_.joinable()) return;
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return error_ || stored_ == pushed_; });
  if (error_) std::rethrow_exception(error_);
}

FrameWriter::PreparedFrame FrameWriter::prepare(Frame& frame, Recycled& recycled, FrameWriterTimes& times) {
  if (frame.pending) {
    // The last frame's arrays take this one's values: no fresh pages to fault in for every frame.
    frame.diagnostics = std::move(recycled.diagnostics);
    frame.displacement = std::move(recycled.displacement);
  }
  const Stopwatch receiving;
  frame.complete();
  times.receiving += receiving.seconds();
  const Stopwatch preparing;
  PreparedFrame prepared = output_.prepareFrame(frame);
  times.preparing += preparing.seconds();
  recycled.diagnostics = std::move(frame.diagnostics);
  recycled.displacement = std::move(frame.displacement);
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
  Recycled recycled;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] {
      return stopping_ || error_ || (!frames_.empty() && preparing_ + prepared_.size() < kPreparedAhead);
    });
    if (stopping_ || error_) return;
    auto [place, frame] = std::move(frames_.front());
    frames_.pop_front();
    ++preparing_;
    changed_.notify_all();  // room in the queue for the solver
    FrameWriterTimes times;
    std::optional<PreparedFrame> prepared;
    recordingFailure(lock, [&] { prepared.emplace(prepare(frame, recycled, times)); });
    if (prepared) prepared_.emplace(place, std::move(*prepared));
    times_.receiving += times.receiving;
    times_.preparing += times.preparing;
    --preparing_;
    changed_.notify_all();
  }
}

void FrameWriter::storeFrames() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || error_ || prepared_.count(stored_) > 0; });
    if (stopping_ || error_) return;
    const auto next = prepared_.find(stored_);
    PreparedFrame frame = std::move(next->second);
    prepared_.erase(next);
    changed_.notify_all();  // room for the next frame to prepare
    recordingFailure(lock, [&] { store(frame); });
    ++stored_;
    changed_.notify_all();
  }
}

}  // namespace hexflesh::solver
