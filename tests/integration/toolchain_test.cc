// The build's promise that every system library is found, linked and working: SQLite opens a
// database, a Cyclone DDS participant on the loopback configuration round-trips a sample of a
// type generated from our IDL, and a gRPC server generated from our .proto answers on
// 127.0.0.1. Later issues build the product on exactly these paths.
#include <chrono>
#include <cstring>
#include <memory>
#include <thread>

#include <dds/dds.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "conelab/v1/rig_service.grpc.pb.h"
#include "conelab_stream.h"

namespace conelab {
namespace {

TEST(Toolchain, SqliteStoresAndReadsARow) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(":memory:", &db), SQLITE_OK);
  char* error = nullptr;
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE t(x REAL); INSERT INTO t VALUES (0.25);", nullptr,
                         nullptr, &error),
            SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT x FROM t", -1, &stmt, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_double(stmt, 0), 0.25);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

TEST(Toolchain, CycloneDdsRoundTripsAGeneratedTypeOnLoopback) {
  // The test's environment points CYCLONEDDS_URI at deploy/cyclonedds-loopback.xml.
  ASSERT_NE(std::getenv("CYCLONEDDS_URI"), nullptr);
  const dds_entity_t participant = dds_create_participant(91, nullptr, nullptr);
  ASSERT_GT(participant, 0) << dds_strretcode(participant);
  const dds_entity_t topic = dds_create_topic(participant, &conelab_dds_PoseSample_desc,
                                              "conelab_toolchain_pose", nullptr, nullptr);
  ASSERT_GT(topic, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(reader, 0);
  ASSERT_GT(writer, 0);

  conelab_dds_PoseSample sample;
  std::memset(&sample, 0, sizeof sample);
  std::strcpy(sample.rig_id, "rig-test");
  sample.point_index = 3;
  sample.actual_quaternion[0] = 1.0;
  sample.actual_position_m[2] = 0.6;
  ASSERT_EQ(dds_write(writer, &sample), DDS_RETCODE_OK);

  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  int32_t taken = 0;
  for (int attempt = 0; attempt < 200 && taken <= 0; ++attempt) {
    taken = dds_take(reader, samples, info, 1, 1);
    if (taken <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(taken, 1);
  const auto* got = static_cast<const conelab_dds_PoseSample*>(samples[0]);
  EXPECT_STREQ(got->rig_id, "rig-test");
  EXPECT_EQ(got->point_index, 3);
  EXPECT_EQ(got->actual_position_m[2], 0.6);
  dds_return_loan(reader, samples, taken);
  EXPECT_EQ(dds_delete(participant), DDS_RETCODE_OK);
}

TEST(Toolchain, GeneratedGrpcServiceAnswersOnLoopback) {
  // The generated base service answers UNIMPLEMENTED for every method: enough to prove that
  // the stubs, the server and the channel link and talk over 127.0.0.1.
  v1::RigService::Service service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  const std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  ASSERT_GT(port, 0);
  const auto stub = v1::RigService::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  v1::RigInfo info;
  const grpc::Status status = stub->GetRigInfo(&context, v1::GetRigInfoRequest(), &info);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNIMPLEMENTED);
  server->Shutdown();
}

}  // namespace
}  // namespace conelab
