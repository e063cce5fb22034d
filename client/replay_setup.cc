#include "client/replay_setup.h"

#include <grpcpp/grpcpp.h>

#include "absl/strings/str_cat.h"
#include "proto/proto_conversion.h"

namespace posestream::client {

absl::StatusOr<PreparedReplay> PrepareReplay(const ReplaySource& s) {
  if (s.dataset.empty() || s.model.empty())
    return absl::InvalidArgumentError("--dataset and --model are required");
  PreparedReplay p;
  absl::StatusOr<core::TrialData> trial = core::ReadTrial(
      s.dataset, core::TrialId{s.subject, s.action, s.trial, s.camera});
  if (!trial.ok()) return trial.status();
  p.trial = std::move(*trial);
  const bool has_truth =
      p.trial.ground_truth && p.trial.ground_truth->size() > 0;
  // Live use has no ground truth, so auto is the default; ground_truth is
  // the HumanEva protocol's start, for evaluation.
  const std::string init = s.init.empty() ? "auto" : s.init;
  if (init != "ground_truth" && init != "auto") {
    return absl::InvalidArgumentError(
        absl::StrCat("--init must be ground_truth or auto, got '", init, "'"));
  }
  int64_t first = s.first_frame;
  if (init == "ground_truth") {
    if (!has_truth)
      return absl::FailedPreconditionError(
          "--init ground_truth needs the video's ground truth");
    first = std::max(first, p.trial.ground_truth->frames.front());
  }
  absl::StatusOr<JpegFrames> frames =
      ReadJpegFrames(p.trial.video_path, first, s.last_frame);
  if (!frames.ok()) return frames.status();
  p.frames = std::move(*frames);
  absl::StatusOr<JpegFrames> background =
      ReadJpegFrames(p.trial.background_path, 0, s.background_frames - 1);
  if (!background.ok()) return background.status();

  v1::CreateSessionRequest& r = p.request;
  *r.mutable_camera() = wire::ToProto(p.trial.calibration);
  r.set_motion_model(s.model);
  *r.mutable_tracker() = s.tracker;
  for (const std::string& b : background->jpeg) r.add_background_jpeg(b);
  if (init == "ground_truth") {
    const core::Joints* pose =
        p.trial.ground_truth->Find(p.frames.indices.front());
    if (!pose)
      return absl::FailedPreconditionError(
          "the first streamed frame has no ground truth to start from");
    for (int j = 0; j < core::kNumJoints; ++j) {
      v1::Point3* q = r.mutable_initial_pose()->add_joints();
      q->set_x((*pose)(0, j));
      q->set_y((*pose)(1, j));
      q->set_z((*pose)(2, j));
    }
  }
  return p;
}

absl::StatusOr<std::string> CreateRemoteSession(
    Connection& connection, const v1::CreateSessionRequest& request) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  connection.Prepare(&ctx, request.session_id());
  v1::Session session;
  const grpc::Status st =
      connection.tracker()->CreateSession(&ctx, request, &session);
  if (!st.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(st.error_code()),
                        absl::StrCat("CreateSession: ", st.error_message()));
  }
  return session.session_id();
}

absl::Status CloseRemoteSession(Connection& connection, const std::string& id) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  connection.Prepare(&ctx, id);
  v1::CloseSessionRequest req;
  req.set_session_id(id);
  v1::Session session;
  const grpc::Status st =
      connection.tracker()->CloseSession(&ctx, req, &session);
  if (!st.ok())
    return absl::Status(static_cast<absl::StatusCode>(st.error_code()),
                        absl::StrCat("CloseSession: ", st.error_message()));
  return absl::OkStatus();
}

}  // namespace posestream::client
