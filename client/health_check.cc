#include "client/health_check.h"

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <mutex>

#include "absl/strings/str_cat.h"

namespace posestream::client {

absl::StatusOr<bool> CheckServing(const std::string& server,
                                  const ClientSecurity& security,
                                  std::chrono::milliseconds timeout) {
  absl::StatusOr<std::unique_ptr<Connection>> connection =
      Connection::Open(server, security);
  if (!connection.ok()) return connection.status();
  grpc::GenericStub stub((*connection)->channel());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + timeout);
  // HealthCheckRequest{service: ""} encodes to no bytes; the response is field
  // 1, a varint.
  grpc::Slice empty("", 0);
  grpc::ByteBuffer request(&empty, 1), response;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  grpc::Status status;
  stub.UnaryCall(&ctx, "/grpc.health.v1.Health/Check", grpc::StubOptions(),
                 &request, &response, [&](grpc::Status s) {
                   std::lock_guard<std::mutex> lock(mu);
                   status = std::move(s);
                   done = true;
                   cv.notify_one();
                 });
  {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock,
            [&] { return done; });  // the call's deadline bounds this wait
  }
  if (!status.ok()) {
    return absl::UnavailableError(
        absl::StrCat("health check of ", server, ": ", status.error_message()));
  }
  std::vector<grpc::Slice> slices;
  if (!response.Dump(&slices).ok())
    return absl::InternalError("health check: unreadable response");
  std::string bytes;
  for (const grpc::Slice& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return bytes.size() == 2 && bytes[0] == 0x08 && bytes[1] == 0x01;
}

}  // namespace posestream::client
