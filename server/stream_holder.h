#ifndef POSESTREAM_SERVER_STREAM_HOLDER_H_
#define POSESTREAM_SERVER_STREAM_HOLDER_H_

#include <functional>

namespace posestream::server {

// The one stream that may track a session's frames now (SessionEntry::stream).
// A newer stream of the session's owner takes the session over from it
// (DESIGN §6): a client whose connection dropped without a goodbye must not be
// locked out of its own session until the server notices.
class StreamHolder {
 public:
  virtual ~StreamHolder() = default;
  // Called with the session's lock held when a newer stream takes the session:
  // from then on this stream tracks nothing and ends with ABORTED. Returns
  // what must run once that lock is dropped (ending the stream now, when
  // nothing of it is in flight), or an empty function.
  virtual std::function<void()> Supersede() = 0;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_STREAM_HOLDER_H_
