#ifndef POSESTREAM_SERVER_ANSWER_HISTORY_H_
#define POSESTREAM_SERVER_ANSWER_HISTORY_H_

#include <cstdint>
#include <deque>
#include <string>

namespace posestream::server {

// The answers to a session's last tracked frames. A client that lost answers
// (its connection dropped, its stream was taken over) sends those frames
// again: a frame kept here, with the same JPEG bytes, gets the same answer and
// the filter does not step twice. Bounded, as every kept answer costs about
// 1 KB per session.
class AnswerHistory {
 public:
  struct Answer {
    int64_t frame_index = 0;
    uint32_t jpeg_crc = 0;  // CRC-32 of the frame's JPEG bytes
    std::string answer;     // a serialized v1::PoseEstimate
  };

  explicit AnswerHistory(int capacity = 16);

  // Keeps `answer`, dropping the oldest beyond the capacity.
  void Add(Answer answer);
  // The answer to frame `frame_index` if it is kept and its JPEG had this
  // CRC, else null.
  const std::string* Find(int64_t frame_index, uint32_t jpeg_crc) const;
  // The answer to the last tracked frame (what a snapshot keeps), or null.
  const Answer* newest() const;

 private:
  std::size_t capacity_;
  std::deque<Answer> answers_;  // oldest first
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_ANSWER_HISTORY_H_
