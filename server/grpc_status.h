// The one mapping from conelab::Status to grpc::Status (the codes are the same numbers).
#pragma once

#include <grpcpp/support/status.h>

#include "core/common/status.h"

namespace conelab::server {

inline grpc::Status ToGrpcStatus(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(status.code())),
                      status.message());
}

}  // namespace conelab::server
