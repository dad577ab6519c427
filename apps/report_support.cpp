#include "apps/report_support.hpp"

#include <filesystem>

#include "apps/report/report_page.hpp"
#include "apps/view/viewer_page.hpp"
#include "bench/replay_view.hpp"
#include "bench/study_report.hpp"
#include "common/atomic_file.hpp"

namespace etdmpc::apps {
namespace {

/// `text` inside an HTML attribute value in double quotes.
std::string html_attribute(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '&') {
      out += "&amp;";
    } else if (ch == '"') {
      out += "&quot;";
    } else if (ch == '<') {
      out += "&lt;";
    } else if (ch == '>') {
      out += "&gt;";
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace

std::string record_meta(const std::string& record) {
  return "<meta name=\"etdmpc-view-record\" content=\"" +
         html_attribute(std::filesystem::path(record).filename().string()) + "\">";
}

std::string replay_html(const std::string& record_file, const nlohmann::json& data) {
  std::string page(reinterpret_cast<const char*>(kViewerPage), kViewerPageSize);
  const std::string marker = "<!--ETDMPC_VIEW_RECORD-->";
  page.replace(page.find(marker), marker.size(), record_meta(record_file));
  return bench::replay_page(page, data);
}

std::string write_study_report(const nlohmann::json& data, const std::string& report_file) {
  const std::vector<std::string> records = bench::replays_to_write(data, report_file);
  for (const std::string& record : records) {
    const nlohmann::json replay = bench::replay_data(bench::read_run_record(record), record);
    write_file_atomically(record + ".html", replay_html(record, replay));
  }
  const std::string page(reinterpret_cast<const char*>(kReportPage), kReportPageSize);
  write_file_atomically(report_file, bench::report_page(page, data));
  return "report: " + report_file +
         (records.empty() ? std::string()
                          : " (and " + std::to_string(records.size()) + " replay page(s))");
}

}  // namespace etdmpc::apps
