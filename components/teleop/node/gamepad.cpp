// The game controller through SDL's GameController API (any controller SDL has a mapping for:
// Xbox, PlayStation, Switch Pro, 8BitDo, ...), and the test mode that drives an SDL virtual
// controller of type game controller from a timeline, so the same SDL path is exercised.
//
// Only SDL's game controller and event subsystems are started (no video): SDL then delivers
// controller events whatever window has the focus once SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS
// is set. SDL is started, polled and stopped on one thread at a time: the node's activation,
// then its timer, then its shutdown.
#include <SDL.h>

#include <array>
#include <stdexcept>
#include <string>

#include "device.hpp"

namespace ascento::teleop {
namespace {

// SDL's own order is the core's (teleop_config.hpp); names are mapped through SDL, never by
// position, but the axis enum is passed straight on.
static_assert(static_cast<int>(PadAxis::kLeftX) == SDL_CONTROLLER_AXIS_LEFTX);
static_assert(static_cast<int>(PadAxis::kRightTrigger) == SDL_CONTROLLER_AXIS_TRIGGERRIGHT);

std::string sdl_error() {
  const char* e = SDL_GetError();
  return e != nullptr && *e != '\0' ? e : "no reason given";
}

// SDL's subsystems for the lifetime of the device, also when its constructor throws.
class SdlSession {
 public:
  SdlSession() {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_Init(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS) != 0) {
      throw std::runtime_error(
          "game controller: SDL could not start its game controller support (" + sdl_error() + ")");
    }
  }
  ~SdlSession() { SDL_Quit(); }
  SdlSession(const SdlSession&) = delete;
  SdlSession& operator=(const SdlSession&) = delete;
};

SDL_GameControllerButton button_named(const std::string& name, const std::string& key) {
  if (name == kNoButton) return SDL_CONTROLLER_BUTTON_INVALID;
  const SDL_GameControllerButton b = SDL_GameControllerGetButtonFromString(name.c_str());
  if (b == SDL_CONTROLLER_BUTTON_INVALID) {
    throw std::runtime_error("game controller: this SDL (" + std::to_string(SDL_MAJOR_VERSION) +
                             "." + std::to_string(SDL_MINOR_VERSION) + ") has no button '" + name +
                             "' (teleop.gamepad.buttons." + key + ")");
  }
  return b;
}

// [-1, 1] from SDL's axis value; triggers read 0..1.
double unit_of(Sint16 raw) { return raw >= 0 ? raw / 32767.0 : raw / 32768.0; }

class SdlGamepad final : public InputDevice {
 public:
  SdlGamepad(const TeleopConfig& config, std::optional<PadTimeline> virtual_timeline)
      : c_(config.gamepad),
        v_axis_(static_cast<SDL_GameControllerAxis>(c_.v_axis)),
        omega_axis_(static_cast<SDL_GameControllerAxis>(c_.omega_axis)) {
    deadman_ = button_named(c_.deadman, "deadman");
    for (std::size_t i = 0; i < kActionCount; ++i) {
      buttons_[i] = button_named(c_.buttons[i], std::string(kActionNames[i]));
    }
    if (virtual_timeline) {
      // The test mode reads its own virtual controller only, whatever else is plugged in.
      timeline_.emplace(std::move(*virtual_timeline));
      open_controller(attach_virtual(), /*at_start=*/true);
      return;
    }
    int controllers = 0;
    const int joysticks = SDL_NumJoysticks();
    std::string unmapped;
    for (int i = 0; i < joysticks && pad_ == nullptr; ++i) {
      if (!SDL_IsGameController(i)) {
        const char* n = SDL_JoystickNameForIndex(i);
        unmapped += std::string(unmapped.empty() ? "" : ", ") + "'" + (n ? n : "unnamed") + "'";
        continue;
      }
      if (controllers++ == c_.index) open_controller(i, /*at_start=*/true);
    }
    if (pad_ == nullptr) {
      std::string why = "no game controller found: SDL lists " + std::to_string(joysticks) +
                        " joystick(s), " + std::to_string(controllers) +
                        " of them game controllers";
      if (c_.index > 0) why += " (teleop.gamepad.index is " + std::to_string(c_.index) + ")";
      if (!unmapped.empty()) {
        why += "; without a game controller mapping: " + unmapped +
               " (SDL_GAMECONTROLLERCONFIG can add one)";
      }
      why +=
          ". Plug one in or pair it, check that this user may read /dev/input/event*, or use "
          "--spacemouse or --keyboard";
      throw std::runtime_error(why);
    }
  }

  ~SdlGamepad() override {
    if (pad_ != nullptr) SDL_GameControllerClose(pad_);
    detach_virtual();
  }

  void poll(double t_s, InputState& in) override {
    if (timeline_) {
      // One SDL update per entry, so each entry's states become events even when several are
      // due in one period (a press and its release).
      for (const PadEvent& e : timeline_->due(t_s)) {
        apply(e);
        SDL_PumpEvents();
      }
    }
    SDL_Event e;
    while (SDL_PollEvent(&e) != 0) handle(e, in);
    in.connected = pad_ != nullptr;
    if (pad_ == nullptr) {
      in.deadman = false;
      in.v_axis = 0;
      in.omega_axis = 0;
      return;
    }
    in.deadman = SDL_GameControllerGetButton(pad_, deadman_) != 0;
    in.v_axis = (c_.v_invert ? -1 : 1) * unit_of(SDL_GameControllerGetAxis(pad_, v_axis_));
    in.omega_axis =
        (c_.omega_invert ? -1 : 1) * unit_of(SDL_GameControllerGetAxis(pad_, omega_axis_));
  }

  bool quit_requested() const override { return quit_; }

  std::string description() const override {
    return std::string(timeline_ ? "virtual " : "") + "game controller '" + pad_name_ +
           "': dead-man " + c_.deadman + ", v on " + std::string(name_of(c_.v_axis)) +
           ", omega on " + std::string(name_of(c_.omega_axis));
  }

  std::string take_over_hint() const override {
    const std::string& b = c_.buttons[index_of(Action::kTakeOver)];
    return b != kNoButton ? "press " + b : "release and press the dead-man";
  }
  std::string control_note() const override {
    const std::string& b = c_.buttons[index_of(Action::kTakeOver)];
    if (c_.take_over_on_arm) return "the dead-man takes over control";
    return b != kNoButton ? b + " takes over control"
                          : "no take_over button is mapped: control cannot be taken";
  }

 private:
  void open_controller(int device_index, bool at_start) {
    pad_ = SDL_GameControllerOpen(device_index);
    if (pad_ == nullptr) {
      const std::string why = "game controller: SDL could not open device " +
                              std::to_string(device_index) + " (" + sdl_error() + ")";
      if (at_start) throw std::runtime_error(why);
      say("%s", why.c_str());
      return;
    }
    pad_id_ = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(pad_));
    const char* n = SDL_GameControllerName(pad_);
    pad_name_ = n != nullptr ? n : "unnamed";
    if (!at_start) {
      say("game controller '%s' connected: hold %s to drive", pad_name_.c_str(),
          c_.deadman.c_str());
    }
  }

  void handle(const SDL_Event& e, InputState& in) {
    switch (e.type) {
      case SDL_CONTROLLERDEVICEADDED:
        // `which` is a device index here; the controller opened at start is announced too.
        if (pad_ == nullptr && (!timeline_ || SDL_JoystickIsVirtual(e.cdevice.which))) {
          open_controller(e.cdevice.which, /*at_start=*/false);
        }
        break;
      case SDL_CONTROLLERDEVICEREMOVED:
        if (pad_ != nullptr && e.cdevice.which == pad_id_) {
          SDL_GameControllerClose(pad_);
          pad_ = nullptr;
          pad_id_ = -1;
          say("game controller '%s' removed: stopped sending", pad_name_.c_str());
        }
        break;
      case SDL_CONTROLLERBUTTONDOWN:
        if (pad_ == nullptr || e.cbutton.which != pad_id_) break;
        for (std::size_t i = 0; i < kActionCount; ++i) {
          if (buttons_[i] == e.cbutton.button) in.press(static_cast<Action>(i));
        }
        break;
      default:
        break;
    }
  }

  // ---- test mode: the virtual controller ----

  // Returns the device index of the attached controller.
  int attach_virtual() {
    SDL_VirtualJoystickDesc d{};
    d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    d.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    d.naxes = SDL_CONTROLLER_AXIS_MAX;
    d.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
    d.name = timeline_->name().c_str();
    const int index = SDL_JoystickAttachVirtualEx(&d);
    if (index < 0) {
      throw std::runtime_error("virtual game controller: SDL refused to attach it (" + sdl_error() +
                               ")");
    }
    virtual_joystick_ = SDL_JoystickOpen(index);
    // A controller handle of its own for the bindings: SDL maps the virtual device's buttons and
    // axes onto the controller's, and the timeline names the controller's.
    virtual_pad_ = SDL_GameControllerOpen(index);
    if (virtual_joystick_ == nullptr || virtual_pad_ == nullptr) {
      throw std::runtime_error("virtual game controller: SDL could not open it (" + sdl_error() +
                               ")");
    }
    virtual_id_ = SDL_JoystickInstanceID(virtual_joystick_);
    // A trigger at rest is the bottom of its joystick axis, not its middle.
    set_axis(PadAxis::kLeftTrigger, 0);
    set_axis(PadAxis::kRightTrigger, 0);
    return index;
  }

  void detach_virtual() {
    if (virtual_joystick_ == nullptr) return;
    int index = -1;
    for (int i = 0; i < SDL_NumJoysticks(); ++i) {
      if (SDL_JoystickGetDeviceInstanceID(i) == virtual_id_) index = i;
    }
    SDL_GameControllerClose(virtual_pad_);
    SDL_JoystickClose(virtual_joystick_);
    virtual_pad_ = nullptr;
    virtual_joystick_ = nullptr;
    if (index >= 0) SDL_JoystickDetachVirtual(index);
  }

  void set_axis(PadAxis axis, double value) {
    const auto a = static_cast<SDL_GameControllerAxis>(axis);
    const SDL_GameControllerButtonBind bind = SDL_GameControllerGetBindForAxis(virtual_pad_, a);
    if (bind.bindType != SDL_CONTROLLER_BINDTYPE_AXIS) {
      say("virtual game controller: axis %s has no binding", std::string(name_of(axis)).c_str());
      return;
    }
    const bool trigger = axis == PadAxis::kLeftTrigger || axis == PadAxis::kRightTrigger;
    // Triggers span the joystick axis from its minimum (released) to its maximum.
    const double raw =
        trigger ? -32768.0 + value * 65535.0 : value * (value >= 0 ? 32767.0 : 32768.0);
    SDL_JoystickSetVirtualAxis(virtual_joystick_, bind.value.axis, static_cast<Sint16>(raw));
  }

  void set_button(const std::string& name, bool pressed) {
    const SDL_GameControllerButton b = SDL_GameControllerGetButtonFromString(name.c_str());
    const SDL_GameControllerButtonBind bind = SDL_GameControllerGetBindForButton(virtual_pad_, b);
    if (bind.bindType != SDL_CONTROLLER_BINDTYPE_BUTTON) {
      say("virtual game controller: button %s has no binding", name.c_str());
      return;
    }
    SDL_JoystickSetVirtualButton(virtual_joystick_, bind.value.button, pressed ? 1 : 0);
  }

  void apply(const PadEvent& e) {
    if (virtual_joystick_ != nullptr) {
      for (const auto& [axis, value] : e.axes) set_axis(axis, value);
      for (const auto& [name, pressed] : e.buttons) set_button(name, pressed);
    }
    if (e.detach) {
      detach_virtual();
    } else if (e.attach && virtual_joystick_ == nullptr) {
      try {
        attach_virtual();
      } catch (const std::runtime_error& err) {
        say("%s", err.what());
      }
    }
    if (e.quit) quit_ = true;
  }

  SdlSession sdl_;  // first: started before and stopped after everything else here
  GamepadConfig c_;
  SDL_GameControllerAxis v_axis_, omega_axis_;
  SDL_GameControllerButton deadman_ = SDL_CONTROLLER_BUTTON_INVALID;
  std::array<SDL_GameControllerButton, kActionCount> buttons_{};
  SDL_GameController* pad_ = nullptr;
  SDL_JoystickID pad_id_ = -1;
  std::string pad_name_;
  std::optional<PadTimelinePlayer> timeline_;
  SDL_Joystick* virtual_joystick_ = nullptr;
  SDL_GameController* virtual_pad_ = nullptr;
  SDL_JoystickID virtual_id_ = -1;
  bool quit_ = false;
};

}  // namespace

std::unique_ptr<InputDevice> make_gamepad(const TeleopConfig& config,
                                          std::optional<PadTimeline> virtual_timeline) {
  return std::make_unique<SdlGamepad>(config, std::move(virtual_timeline));
}

}  // namespace ascento::teleop
