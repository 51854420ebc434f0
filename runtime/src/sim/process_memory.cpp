// The hourly memory figures of a soak run (docs/reliability.md, "Soak run of
// the mail robot"): the process's peak
// resident memory (getrusage) and, with glibc, the heap bytes in use (mallinfo2), taken at the
// first scan boundary of each full simulated hour.
#include <ces/sim.hpp>

#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "simulator_state.hpp"

namespace ces {

using namespace sim_detail;

void note_hourly_memory(double sim_seconds, sim_stats& st) {
  if (sim_seconds >= 3600.0 * double(st.peak_rss_mib_by_hour.size() + 1)) {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    st.peak_rss_mib_by_hour.push_back(double(u.ru_maxrss) / 1024.0); // Linux: KiB
#ifdef __GLIBC__
    const struct mallinfo2 m = mallinfo2();
    st.heap_in_use_mib_by_hour.push_back(double(m.uordblks + m.hblkhd) / (1024.0 * 1024.0));
#endif
  }
}

} // namespace ces
