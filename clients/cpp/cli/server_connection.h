// The CLI's connection to a rig server or a lab server, shared by its server commands: the
// options, the client built from them, and how a server's refusal becomes an exit status.
#pragma once

#include <string>
#include <vector>

#include "clients/cpp/cli/args.h"
#include "clients/cpp/client/lab_client.h"
#include "clients/cpp/client/rig_client.h"
#include "proto/convert/results_convert.h"
#include "conelab/v1/rig_service.pb.h"
#include "core/common/status.h"

namespace conelab::cli {

// --token-file, --ca, --cert, --key.
std::vector<OptionSpec> ConnectionOptions();
// The rig server of --server (else $CONELAB_SERVER, else 127.0.0.1:50051), the lab server's
// (else $CONELAB_LAB_SERVER, else 127.0.0.1:50061); a malformed address is a UsageError.
client::RigClient Client(const ParsedArgs& args);
client::LabClient Lab(const ParsedArgs& args);

// Bad input the server refused (it names the field): exit 2.
bool IsInputError(const Status& s);
// A server error: bad input is exit 2 (UsageError), the rest, named by its code, exit 1.
[[noreturn]] void Throw(const Status& s);

// The campaign the command's ID names, git-style: the id itself, or the one campaign whose id
// starts with it (`cmp-` may be left out: 1a2b finds cmp-1a2b…). A prefix two campaigns share is
// a UsageError naming them; one nobody has is passed on as given (the server says NOT_FOUND).
std::string RigCampaignId(const ParsedArgs& args, client::RigClient& rig);
std::string LabCampaignId(const ParsedArgs& args, client::LabClient& lab);

template <typename T>
T Check(StatusOr<T> result) {
  if (!result.ok()) Throw(result.status());
  return *std::move(result);
}


}  // namespace conelab::cli
