# avt::mcap: the MCAP container (https://mcap.dev/spec), written and read here — chunks (zstd from
# Debian's libzstd-dev, LZ4 frames from liblz4-dev, or none), message indexes, the summary, every CRC; a file cut short read up
# to its last valid record — and CDR, ROS 2's message encoding. No other module: the fuzz target
# and any tool can take it alone.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
avt_add_module(mcap
  SOURCES src/mcap.cpp
  PRIVATE_DEPS PkgConfig::ZSTD PkgConfig::LZ4)
