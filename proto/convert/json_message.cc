#include "proto/convert/json_message.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include <google/protobuf/util/json_util.h>

#include "core/common/format.h"
#include "proto/convert/json_locator.h"

namespace conelab {

namespace {

// The field path at the start of a message ("points[3].freq_hz must ...") or in protobuf's
// "(points[1].motion): ..." form.
std::string LeadingPath(const std::string& message) {
  std::string text = message;
  if (!text.empty() && text.front() == '(') {
    const size_t close = text.find(')');
    if (close != std::string::npos) {
      std::string path = text.substr(1, close - 1);
      // protobuf writes "(points[0]) cone_angle: Cannot find field": append the field.
      const size_t rest = text.find_first_not_of(' ', close + 1);
      if (rest != std::string::npos) {
        const size_t colon = text.find(':', rest);
        const std::string field = text.substr(rest, colon == std::string::npos ? 0 : colon - rest);
        if (!field.empty() && field.find(' ') == std::string::npos) path += "." + field;
      }
      return path;
    }
  }
  size_t end = 0;
  while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) ||
                               text[end] == '_' || text[end] == '.' || text[end] == '[' ||
                               text[end] == ']')) {
    ++end;
  }
  return text.substr(0, end);
}

}  // namespace

Status ParseJsonMessage(std::string_view json, std::string_view what,
                        google::protobuf::Message* message) {
  message->Clear();
  const JsonLocator locator(json);
  if (!locator.syntax_error().empty()) {
    return InvalidArgument(std::string(what) + ": " + locator.syntax_error());
  }
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (status.ok()) return Status::Ok();
  std::string detail(status.message().data(), status.message().size());
  // Keep the first line: the parser appends the offending text on later lines.
  if (const auto eol = detail.find('\n'); eol != std::string::npos) detail.resize(eol);
  // The parser quotes the refused value; a huge one is not echoed whole.
  detail = ElideForMessage(detail, 200, 150);
  return LocateFieldError(InvalidArgument(detail), json, what);
}

Status LocateFieldError(const Status& error, std::string_view json, std::string_view what) {
  if (error.ok()) return error;
  const std::string path = LeadingPath(error.message());
  const JsonLocator locator(json);
  if (!path.empty() && locator.syntax_error().empty()) {
    if (const std::optional<int> line = locator.LineOf(path)) {
      return Status(error.code(), std::string(what) + ": line " + std::to_string(*line) + ": " +
                                      error.message());
    }
  }
  return error.WithPrefix(what);
}

StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot read file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Status ReadJsonMessageFile(const std::string& path, google::protobuf::Message* message) {
  StatusOr<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseJsonMessage(*text, path, message);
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
