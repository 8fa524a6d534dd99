// bundlekit: offline global RGB-D bundling. `bundlekit help` lists commands.
#include <iostream>
#include <new>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/third_party_log.h"

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // Every frame allocates and frees the same large buffers (SIFT's scale
  // space, ~50 MB; full-resolution float images). By default glibc hands
  // them back to the kernel at once (mmap above 128 KB, heap trimming) and
  // the next frame page-faults them in again: 15 % of a fr1/xyz reconstruct's
  // CPU time. Keep freed memory for reuse: blocks up to 32 MB come from the
  // heap, and a heap is trimmed only when 256 MB lie free at its top
  // (fr1/xyz 300: CPU user+sys 121 -> 91 s, peak RSS 1320 -> 1337 MB).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  bundle::InitThirdPartyLogging(argv[0]);

  CLI::App app{"bundlekit: offline global RGB-D bundling (BundleFusion-style)",
               "bundlekit"};
  app.require_subcommand(1);
  app.fallthrough(false);
  int exit_code = 0;
  bundle::AddHelpCommand(&app, &exit_code);
  bundle::AddVersionCommand(&app, &exit_code);
  bundle::AddReconstructCommand(&app, &exit_code);
  bundle::AddPlanCommand(&app, &exit_code);
  bundle::AddInfoCommand(&app, &exit_code);
  bundle::AddEvalCommand(&app, &exit_code);
  bundle::AddSynthCommand(&app, &exit_code);
  bundle::AddNistCommand(&app, &exit_code);
  bundle::AddMatchCommand(&app, &exit_code);
  bundle::AddTrackCommand(&app, &exit_code);
  bundle::AddSolveCommand(&app, &exit_code);
  bundle::AddCompareCommand(&app, &exit_code);
  bundle::AddConfigCommand(&app, &exit_code);

  if (argc < 2) {
    std::cerr << app.help();
    return 2;
  }
  const std::string first = argv[1];
  if (first[0] != '-') {
    bool known = false;
    for (const CLI::App* sub :
         app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->check_name(first);
    }
    if (!known) {
      std::cerr << "bundlekit: unknown command '" << first
                << "'; run 'bundlekit help' for the list\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; bad usage is exit code 2.
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const std::bad_alloc&) {
    // The commands turn known limits (the TSDF memory budget) into messages;
    // this is the last line for whatever else ran out of memory.
    std::cerr << "bundlekit " << first
              << ": out of memory (std::bad_alloc); nothing more was "
                 "written. Use smaller inputs or coarser settings (e.g. "
                 "tsdf.voxel_size, tsdf.max_memory_mb)\n";
    return 1;
  }
  bundle::ReportHiddenThirdPartyMessages();
  return exit_code;
}
