// The files of `bundlekit compare` (DESIGN.md job 2) from a
// ComparisonResult (comparison_controller.h), each written atomically:
//   compare.json / compare.csv / compare.md   the table
//   cost_vs_iteration.svg, cost_vs_time.svg    one curve per config
//   poses/<config>.txt                        TUM, keyframe timestamps
//                                             (a problem file: the pose
//                                             index)
//   report.html                               all of it on one page
// (problem.bin, the problem at its start, is the caller's: it is written
// before the solves.)
#ifndef LIBBUNDLE_CONTROLLERS_COMPARISON_REPORT_H_
#define LIBBUNDLE_CONTROLLERS_COMPARISON_REPORT_H_

#include <string>
#include <vector>

#include "libbundle/controllers/comparison_controller.h"
#include "libbundle/util/status.h"

namespace bundle {

// A table as aligned text columns (the terminal), Markdown (right-aligned
// numbers from the third column, '|' escaped) and CSV (RFC 4180 quoting).
std::string TerminalTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows);
std::string MarkdownTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows);
std::string CsvTable(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows);

// Writes the files above into `folder` (which must exist, with poses/).
// IoError naming the file that could not be written.
Status WriteComparisonFiles(const ComparisonResult& result,
                            const std::string& folder);

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_COMPARISON_REPORT_H_
