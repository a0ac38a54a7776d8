#pragma once
/// @file debounced_button.h
/// A push button's press edge, debounced: a level must hold for `hold` seconds before it
/// counts, so contact bounce or a single glitched report toggles nothing.

namespace teleloco {

class DebouncedButton {
 public:
  explicit DebouncedButton(double hold = 0.02) : hold_(hold) {}

  /// Feeds the raw level at time t [s]; true exactly once per accepted press.
  bool update(bool pressed, double t) {
    if (pressed != candidate_) {
      candidate_ = pressed;
      since_ = t;
    }
    if (candidate_ != stable_ && t - since_ >= hold_) {
      stable_ = candidate_;
      return stable_;
    }
    return false;
  }
  bool pressed() const { return stable_; }

 private:
  double hold_;
  bool candidate_ = false;
  bool stable_ = false;
  double since_ = 0.0;
};

}  // namespace teleloco
