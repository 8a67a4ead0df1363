#include "proto/convert/json_message.h"

#include <fstream>
#include <sstream>

#include <google/protobuf/util/json_util.h>

namespace conelab {

Status ParseJsonMessage(std::string_view json, std::string_view what,
                        google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  message->Clear();
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (status.ok()) return Status::Ok();
  std::string detail(status.message().data(), status.message().size());
  // Keep the first line: the parser appends the offending text on later lines.
  if (const auto eol = detail.find('\n'); eol != std::string::npos) detail.resize(eol);
  return InvalidArgument(std::string(what) + ": " + detail);
}

Status ReadJsonMessageFile(const std::string& path, google::protobuf::Message* message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot read file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseJsonMessage(text.str(), path, message);
}

std::string MessageToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

}  // namespace conelab
