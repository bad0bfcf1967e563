#pragma once
// Layer report: the run report a person reads. Reads only a run folder's files; never runs a
// simulator, network or navigator.
//
// The report's style and episode viewer script: lib/report/assets/report.css and report.js,
// compiled in by cmake/EmbedAssets.cmake (lib/report/CMakeLists.txt), so report.html needs no
// file beside it.
namespace smartway::report {

extern const char* const kReportCss;
extern const char* const kReportJs;

}  // namespace smartway::report
