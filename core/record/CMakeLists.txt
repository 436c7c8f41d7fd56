# avt::record: a run recorded as MCAP — the session recorder on the journal's writer thread (ROS 2
# messages: ros2msg schemas, CDR), the log rebuilt from a recording (docs/RECORDING.md).
avt_add_module(record
  SOURCES src/session_recorder.cpp src/recording.cpp
  PUBLIC_DEPS avt::mcap avt::cell avt::base Eigen3::Eigen)
