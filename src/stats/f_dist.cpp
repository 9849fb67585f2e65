// The F distribution's upper tail, in one place for t1way and for checking printed tests.
#include <boost/math/distributions/fisher_f.hpp>

#include "stats/stats.hpp"

namespace efference::stats {

double f_upper_tail(double F, double df1, double df2) {
  if (!(F > 0.0)) return 1.0;
  const boost::math::fisher_f dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, F));
}

}  // namespace efference::stats
