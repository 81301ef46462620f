// ArduPilot DataFlash logs (.bin), self-describing through their FMT messages (pymavlink's
// DFReader and AP_Logger's LogStructure.h are the references, see docs/formats.md): the IMU
// streams (IMU, ACC, GYR per instance, and the old IMU2/IMU3 names) and MAG, whose logged
// field has the firmware's calibration applied and is given back raw here, with the log's
// parameters. A tail cut short is read up to the cut; damage is passed by scanning for the
// next message header, with a warning giving the offset.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

// By the file's first bytes: a DataFlash message header (A3 95) holding an FMT message.
bool is_dataflash(const std::string& path);

Expected<LogContents> inspect_dataflash(const std::string& path, const ProgressCallback& progress = {});

Status read_dataflash(const std::string& path, const LogStream& stream, const LogSink& sink,
                      const ProgressCallback& progress = {});

}  // namespace triax::io
