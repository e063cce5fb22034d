#include "server/answer_history.h"

#include <algorithm>

namespace posestream::server {

AnswerHistory::AnswerHistory(int capacity)
    : capacity_(static_cast<std::size_t>(std::max(1, capacity))) {}

void AnswerHistory::Add(Answer answer) {
  answers_.push_back(std::move(answer));
  while (answers_.size() > capacity_) answers_.pop_front();
}

const std::string* AnswerHistory::Find(int64_t frame_index,
                                       uint32_t jpeg_crc) const {
  for (const Answer& a : answers_) {
    if (a.frame_index == frame_index && a.jpeg_crc == jpeg_crc)
      return &a.answer;
  }
  return nullptr;
}

const AnswerHistory::Answer* AnswerHistory::newest() const {
  return answers_.empty() ? nullptr : &answers_.back();
}

}  // namespace posestream::server
