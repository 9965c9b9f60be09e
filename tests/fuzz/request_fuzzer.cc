// libFuzzer over the server's request path without the network: arbitrary
// bytes → a Teach or Recognize request message (packed xyz/rgb or the ROS
// PointCloud2 layout) → the wire checks
// (CloudFromProto) → PrepareCloud → description → the memory, or an
// AnswerReview request → its action's and label's checks. Anything but a
// clean status is a bug. The first byte picks the request kind (bit 1: a
// review answer; else bit 0: teach or recognize).
#include <google/protobuf/stubs/logging.h>

#include <cstddef>
#include <cstdint>
#include <memory>

#include "memory/perceptual_memory.h"
#include "objmem/v1/perceptual_memory.pb.h"
#include "recognition/cloud_validation.h"
#include "recognition/object_view.h"
#include "server/objmem_server.h"
#include "server/proto_conversion.h"

namespace {

objmem::PerceptualMemory& Memory() {
  static objmem::PerceptualMemory* memory =
      objmem::PerceptualMemory::Create(
          objmem::ServiceDefaultRecognitionOptions())
          ->release();
  return *memory;
}

}  // namespace

// Protobuf logs every string field with invalid UTF-8 it refuses to parse;
// at thousands of inputs a second that is only noise.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  if (data[0] & 2) {
    // A review answer: its action and label checked as the service does.
    objmem::v1::AnswerReviewRequest answer;
    if (!answer.ParseFromArray(data + 1, static_cast<int>(size - 1))) return 0;
    absl::StatusOr<objmem::storage::ReviewAction> action =
        objmem::server::ReviewActionFromProto(answer.action());
    if (action.ok() && *action == objmem::storage::ReviewAction::kCorrect) {
      (void)objmem::ValidateLabel(answer.label());
    }
    return 0;
  }
  const bool teach = data[0] & 1;
  objmem::v1::TeachRequest teach_request;
  objmem::v1::RecognizeRequest recognize_request;
  const objmem::v1::PointCloud* proto;
  if (teach) {
    if (!teach_request.ParseFromArray(data + 1, static_cast<int>(size - 1))) {
      return 0;
    }
    proto = &teach_request.cloud();
  } else {
    if (!recognize_request.ParseFromArray(data + 1,
                                          static_cast<int>(size - 1))) {
      return 0;
    }
    proto = &recognize_request.cloud();
  }
  absl::StatusOr<objmem::PointCloud> cloud =
      objmem::server::CloudFromProto(*proto, 100'000);
  if (!cloud.ok()) return 0;
  absl::StatusOr<objmem::PointCloud> prepared =
      objmem::PrepareCloud(*std::move(cloud));
  if (!prepared.ok()) return 0;
  objmem::PerceptualMemory& memory = Memory();
  absl::StatusOr<objmem::ObjectView> view =
      objmem::DescribePreparedCloud(*prepared, memory.options());
  if (!view.ok()) return 0;
  if (teach) {
    // Bounded: the memory forgets everything now and then.
    if (memory.size() > 200) (void)memory.ForgetCategory(teach_request.label());
    (void)memory.Teach(teach_request.label(), *std::move(view), {});
  } else {
    const int top_k =
        recognize_request.has_top_k() ? recognize_request.top_k() : 1;
    (void)memory.Recognize(*view, top_k);
  }
  return 0;
}
