// The seam's messages to and from their DDS types, and what a message from the network must pass.
#include <cmath>
#include <limits>

#include <doctest/doctest.h>

#include "wire.h"

using namespace avt;

TEST_CASE("wire: a command and a status survive the conversion both ways") {
  cell::OperatorCommand c;
  c.sequence = 42;
  c.stamp_s = 3.5;
  c.stylus_read = c.stylus_finite = true;
  c.stylus_stamp_s = 3.49;
  c.stylus = {0.4, -0.1, 0.3};
  c.deadman = true;
  c.speed_factor = 0.5;
  c.aborts = 2;
  c.resets = 1;
  c.reregisters = 7;
  avteleop_msgs_msg_dds__OperatorCommand_ wc{};
  link::wire::ToWire(c, 99, 1.7e9 + 0.25, &wc);
  CHECK(wc.session == 99);
  CHECK(wc.counter == 42);
  CHECK(wc.header.stamp.sec == 1700000000);
  CHECK(wc.header.stamp.nanosec == 250000000u);
  cell::OperatorCommand back;
  const char* why = nullptr;
  REQUIRE(link::wire::FromWire(wc, &back, &why));
  CHECK(back.stylus == c.stylus);
  CHECK(back.deadman);
  CHECK(back.speed_factor == 0.5);
  CHECK(back.aborts == 2);
  CHECK(back.reregisters == 7);

  cell::CellFeedback f;
  f.sequence = 7;
  f.stamp_s = 1.0;
  f.tool = {{0.5, 0.0, 0.3}, {0.01, 0, 0}, {0, 0, -0.1}, 0.99, true};
  f.state = safety::State::kEngaged;
  f.feedback = true;
  f.d = 0.002;
  f.force = {0, 0, 5.8};
  f.X_BW = Eigen::Translation3d(0.5, 0, 0.27) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  f.workpiece_version = 3;
  f.joints = 6;
  f.q = {0.1, -1.5, 1.5, 0.0, 1.5, 0.2, 0.0};
  avteleop_msgs_msg_dds__CellStatus_ ws{};
  link::wire::ToWire(f, 5, 0.0, &ws);
  cell::CellFeedback fb;
  REQUIRE(link::wire::FromWire(ws, &fb, &why));
  CHECK(fb.state == safety::State::kEngaged);
  CHECK(fb.tool.p == f.tool.p);
  CHECK(fb.tool.valid);
  CHECK(fb.force == f.force);
  CHECK((fb.X_BW.matrix() - f.X_BW.matrix()).norm() < 1e-12);
  CHECK(fb.joints == 6);
  CHECK(fb.q[5] == 0.2);
}

TEST_CASE("wire: what must not reach a site is refused, naming the field") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  avteleop_msgs_msg_dds__OperatorCommand_ c{};
  c.speed_factor = 1.0;
  c.stylus_read = c.stylus_finite = true;
  cell::OperatorCommand out;
  const char* why = nullptr;
  REQUIRE(link::wire::FromWire(c, &out, &why));
  c.stylus.y = nan;  // said finite, is not
  CHECK_FALSE(link::wire::FromWire(c, &out, &why));
  CHECK(std::string(why).find("stylus") != std::string::npos);
  c.stylus_finite = false;  // a stylus that says it failed is passed on (the robot site holds on it)
  CHECK(link::wire::FromWire(c, &out, &why));
  CHECK_FALSE(out.stylus_finite);
  c.speed_factor = 0.0;
  CHECK_FALSE(link::wire::FromWire(c, &out, &why));
  CHECK(std::string(why).find("speed_factor") != std::string::npos);
  c.speed_factor = 1.0;
  c.stamp_s = std::numeric_limits<double>::infinity();
  CHECK_FALSE(link::wire::FromWire(c, &out, &why));

  avteleop_msgs_msg_dds__CellStatus_ s{};
  s.workpiece.orientation.w = 1.0;
  cell::CellFeedback f;
  REQUIRE(link::wire::FromWire(s, &f, &why));
  s.state = 6;
  CHECK_FALSE(link::wire::FromWire(s, &f, &why));
  CHECK(std::string(why).find("state") != std::string::npos);
  s.state = 0;
  s.joints = 8;
  CHECK_FALSE(link::wire::FromWire(s, &f, &why));
  s.joints = 2;
  s.q[1] = nan;
  CHECK_FALSE(link::wire::FromWire(s, &f, &why));
  s.q[1] = 0.0;
  s.workpiece.orientation.w = 0.5;  // not a rotation
  CHECK_FALSE(link::wire::FromWire(s, &f, &why));
  s.workpiece.orientation.w = 1.0;
  s.force.z = nan;
  CHECK_FALSE(link::wire::FromWire(s, &f, &why));
  CHECK(std::string(why).find("force") != std::string::npos);
}
