#include "server/service_log.h"

#include <sys/stat.h>
#include <systemd/sd-daemon.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <grpc/support/log.h>
#include <grpcpp/server_context.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/sinks/systemd_sink.h>

namespace conelab::server {
namespace {

// True when stderr is the journal stream systemd connected ($JOURNAL_STREAM is "DEV:INODE" of
// it): a child whose stderr was redirected elsewhere keeps the variable but not the stream.
bool StderrIsJournal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  struct stat st {};
  if (fstat(2, &st) != 0) return false;
  const std::string expected = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  return expected == stream;
}

void GrpcLogToSpdlog(gpr_log_func_args* args) {
  // gRPC's info lines are chatter for an operator: debug here.
  const spdlog::level::level_enum level =
      args->severity == GPR_LOG_SEVERITY_ERROR ? spdlog::level::err : spdlog::level::debug;
  std::string_view message = args->message != nullptr ? args->message : "";
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.remove_suffix(1);
  spdlog::log(level, "grpc: {} ({}:{})", message, args->file != nullptr ? args->file : "", args->line);
}

bool StatusIsExpectedEnd(grpc::StatusCode code) {
  return code == grpc::StatusCode::CANCELLED || code == grpc::StatusCode::DEADLINE_EXCEEDED;
}

spdlog::level::level_enum LevelOfRefusal(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::CANCELLED:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return spdlog::level::debug;
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return spdlog::level::warn;
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::DATA_LOSS:
      return spdlog::level::err;
    default:
      return spdlog::level::info;
  }
}

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "UNKNOWN";
  }
}

class RefusalLog : public grpc::experimental::Interceptor {
 public:
  explicit RefusalLog(grpc::experimental::ServerRpcInfo* info) : info_(info) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    using grpc::experimental::InterceptionHookPoints;
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      if (!status.ok()) {
        const grpc::StatusCode code = status.error_code();
        const std::string peer = info_->server_context() != nullptr ? info_->server_context()->peer() : "";
        spdlog::log(LevelOfRefusal(code), "{} {} {}: {} (from {})",
                    StatusIsExpectedEnd(code) ? "ended" : "refused", info_->method(),
                    CodeName(code), status.error_message(), peer);
      }
    }
    methods->Proceed();
  }

 private:
  grpc::experimental::ServerRpcInfo* info_;
};

class RefusalLogFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new RefusalLog(info);
  }
};

}  // namespace

Status InitServiceLog(std::string_view program, std::string_view level_name) {
  // spdlog also takes "warning" (the word the log prints), "trace", "err" and "critical".
  const spdlog::level::level_enum level = spdlog::level::from_str(std::string(level_name));
  // from_str answers "off" for anything it does not know: only "off" itself means off.
  if (level == spdlog::level::off && level_name != "off") {
    return InvalidArgument("--log-level must be one of " + std::string(kLogLevels) + ", got '" +
                           std::string(level_name) + "'");
  }
  std::shared_ptr<spdlog::logger> logger;
  if (StderrIsJournal()) {
    // The journal stamps time and program itself; the level goes as PRIORITY.
    logger = std::make_shared<spdlog::logger>(
        std::string(program), std::make_shared<spdlog::sinks::systemd_sink_mt>(std::string(program)));
  } else {
    logger = std::make_shared<spdlog::logger>(std::string(program),
                                              std::make_shared<spdlog::sinks::stderr_sink_mt>());
    logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %n %l %v", spdlog::pattern_time_type::utc);
  }
  logger->set_level(level);
  logger->flush_on(spdlog::level::trace);  // every line, at once: a crash loses none
  spdlog::set_default_logger(logger);
  // gRPC's messages: in this log, at its level (debug shows gRPC's info lines too).
  gpr_set_log_verbosity(level <= spdlog::level::debug ? GPR_LOG_SEVERITY_INFO : GPR_LOG_SEVERITY_ERROR);
  gpr_set_log_function(GrpcLogToSpdlog);
  return Status::Ok();
}

void NotifyReady(std::string_view status) {
  const std::string message = "READY=1\nSTATUS=" + std::string(status);
  sd_notify(0, message.c_str());
}

void NotifyStopping() { sd_notify(0, "STOPPING=1\nSTATUS=stopping"); }

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> RefusalLogInterceptor() {
  return std::make_unique<RefusalLogFactory>();
}

}  // namespace conelab::server
