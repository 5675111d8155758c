#include "core/reference/bonmin_options.h"

namespace heatmpc {

void ConfigureReferenceBonminBb(Bonmin::BonminSetup* bonmin, double time_limit_s,
                                double allowable_gap) {
  bonmin->initializeOptionsAndJournalist();
  auto options = bonmin->options();
  options->SetStringValue("bonmin.algorithm", "B-BB");
  options->SetNumericValue("bonmin.time_limit", time_limit_s);
  options->SetIntegerValue("bonmin.bb_log_level", 0);
  options->SetIntegerValue("bonmin.nlp_log_level", 0);
  options->SetIntegerValue("bonmin.fp_log_level", 0);
  options->SetIntegerValue("print_level", 0);
  options->SetStringValue("sb", "yes");
  options->SetNumericValue("tol", 1e-10);
  options->SetNumericValue("bonmin.allowable_gap", allowable_gap);
  options->SetNumericValue("bonmin.allowable_fraction_gap", 1e-9);
}

}  // namespace heatmpc
