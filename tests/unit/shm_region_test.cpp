// Region: create/attach, header identity, layout mismatch errors, permissions, restart.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dartcatch/shm/region.hpp"
#include "shm_test_names.hpp"

namespace dartcatch::shm {
namespace {

SegmentConfig small_config() {
  SegmentConfig c;
  c.slot_count = 4;
  c.max_frame_bytes = 10000;
  c.max_readers = 3;
  c.reader_ring_capacity = 4;
  c.telemetry_capacity = 16;
  return c;
}

TEST(ShmRegion, CreateWritesIdentityAndAttachSeesIt) {
  const auto name = test::unique_shm_name();
  auto created = Region::create(name, small_config());
  ASSERT_TRUE(created.has_value()) << created.error().message;
  const SegmentHeader& h = created->header();
  EXPECT_EQ(h.magic, segment_magic);
  EXPECT_EQ(h.layout_version, layout_version);
  EXPECT_EQ(h.state.load(), SegmentState::live);
  EXPECT_NE(h.creation_id, 0u);
  EXPECT_EQ(created->size(), compute_layout(small_config()).total_bytes);

  const SegmentConfig expected = small_config();
  auto attached = Region::attach(name, &expected);
  ASSERT_TRUE(attached.has_value()) << attached.error().message;
  EXPECT_EQ(attached->header().creation_id, h.creation_id);
  EXPECT_FALSE(attached->is_creator());
  EXPECT_NE(attached->base(), created->base());  // two mappings of one segment
  created->header().counters.published.store(7);
  EXPECT_EQ(attached->header().counters.published.load(), 7u);
}

TEST(ShmRegion, PayloadsArePageAlignedAndLayoutFits) {
  const SegmentLayout l = compute_layout(small_config());
  EXPECT_EQ(l.payloads % 4096, 0u);
  EXPECT_EQ(l.payload_stride, 12288u);
  EXPECT_EQ(l.frame_headers % 64, 0u);
  EXPECT_EQ(l.total_bytes, l.payloads + 4 * l.payload_stride);
  EXPECT_LT(l.telemetry, l.payloads);
}

TEST(ShmRegion, PermissionsAre0660ByDefault) {
  const auto name = test::unique_shm_name();
  auto region = Region::create(name, small_config());
  ASSERT_TRUE(region.has_value()) << region.error().message;
  const int fd = shm_open(name.c_str(), O_RDONLY, 0);
  ASSERT_GE(fd, 0);
  struct stat st {};
  ASSERT_EQ(fstat(fd, &st), 0);
  close(fd);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST(ShmRegion, MemoryPreparationOutcomeIsReported) {
  auto region = Region::create(test::unique_shm_name(), small_config());
  ASSERT_TRUE(region.has_value()) << region.error().message;
  EXPECT_TRUE(region->memory().prefaulted);
  if (!region->memory().locked) {
    EXPECT_NE(region->memory().lock_errno, 0);
  }
  EXPECT_FALSE(region->memory().describe().empty());
}

TEST(ShmRegion, AttachWithOtherLayoutVersionNamesTheField) {
  const auto name = test::unique_shm_name();
  auto region = Region::create(name, small_config());
  ASSERT_TRUE(region.has_value());
  region->header().layout_version = layout_version + 1;
  auto attached = Region::attach(name);
  ASSERT_FALSE(attached.has_value());
  EXPECT_NE(attached.error().message.find("layout_version: segment has " + std::to_string(layout_version + 1) +
                                           ", this process expects " + std::to_string(layout_version)), std::string::npos)
      << attached.error().message;
  EXPECT_NE(attached.error().message.find(name), std::string::npos);
}

TEST(ShmRegion, AttachWithOtherStructSizeIsRefused) {
  const auto name = test::unique_shm_name();
  auto region = Region::create(name, small_config());
  ASSERT_TRUE(region.has_value());
  region->header().frame_header_bytes += 8;
  auto attached = Region::attach(name);
  ASSERT_FALSE(attached.has_value());
  EXPECT_NE(attached.error().message.find("frame_header_bytes"), std::string::npos) << attached.error().message;
}

TEST(ShmRegion, AttachExpectingOtherConfigNamesEveryDifference) {
  const auto name = test::unique_shm_name();
  auto region = Region::create(name, small_config());
  ASSERT_TRUE(region.has_value());
  SegmentConfig other = small_config();
  other.slot_count = 8;
  other.max_readers = 2;
  auto attached = Region::attach(name, &other);
  ASSERT_FALSE(attached.has_value());
  const std::string& m = attached.error().message;
  EXPECT_NE(m.find("slot_count: segment has 4, this process expects 8"), std::string::npos) << m;
  EXPECT_NE(m.find("max_readers: segment has 3, this process expects 2"), std::string::npos) << m;
}

TEST(ShmRegion, AttachToForeignObjectIsRefused) {
  const auto name = test::unique_shm_name();
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(ftruncate(fd, 8192), 0);
  close(fd);
  auto attached = Region::attach(name);
  shm_unlink(name.c_str());
  ASSERT_FALSE(attached.has_value());
  EXPECT_NE(attached.error().message.find("magic"), std::string::npos) << attached.error().message;
}

TEST(ShmRegion, AttachToMissingNameFails) {
  auto attached = Region::attach(test::unique_shm_name());
  ASSERT_FALSE(attached.has_value());
  EXPECT_NE(attached.error().message.find("shm_open"), std::string::npos);
}

TEST(ShmRegion, InvalidConfigIsRefused) {
  SegmentConfig c = small_config();
  c.reader_ring_capacity = 6;
  auto r = Region::create(test::unique_shm_name(), c);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("power of two"), std::string::npos);
  c = small_config();
  c.max_readers = 32;
  EXPECT_FALSE(Region::create(test::unique_shm_name(), c).has_value());
}

TEST(ShmRegion, RecreatingRetiresThePreviousSegment) {
  const auto name = test::unique_shm_name();
  auto first = Region::create(name, small_config());
  ASSERT_TRUE(first.has_value());
  auto reader = Region::attach(name);
  ASSERT_TRUE(reader.has_value());
  auto second = Region::create(name, small_config());
  ASSERT_TRUE(second.has_value()) << second.error().message;
  EXPECT_EQ(reader->header().state.load(), SegmentState::retired);
  EXPECT_NE(second->header().creation_id, reader->header().creation_id);
  auto again = Region::attach(name);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->header().creation_id, second->header().creation_id);
  first = std::move(second);  // the old creator goes away: it must not unlink its successor's name
  EXPECT_TRUE(Region::attach(name).has_value());
}

TEST(ShmRegion, CreatorUnlinksOnDestruction) {
  const auto name = test::unique_shm_name();
  { auto region = Region::create(name, small_config()); ASSERT_TRUE(region.has_value()); }
  EXPECT_FALSE(Region::attach(name).has_value());
}

}  // namespace
}  // namespace dartcatch::shm
