// The desktop platform behind an adapter: a window with a GL 3.3 core context, input, Dear
// ImGui's platform backend, the swap. The GUI's logic (gui.cpp) sees only this interface; the
// GLFW implementation is in platform_glfw.cpp, and tests can inject input through it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "avt/xr/headset.h"

namespace avt::app {

enum class Key { kForward, kBack, kLeft, kRight, kUp, kDown, kDeadman, kZoomIn, kZoomOut, kSpeed100, kSpeed50,
                 kSpeed25, kViewNext, kAbort, kReset, kRecenter, kCount };
const char* KeyName(Key key);  // for --inject: "w", "s", "a", "d", "r", "f", "space", "plus", "minus", "1", "2", "3", "v", "escape", "backspace", "c"
bool KeyFromName(const std::string& name, Key* key);

struct InputState {
  bool down[static_cast<int>(Key::kCount)] = {};
  bool pressed[static_cast<int>(Key::kCount)] = {};  // went down since the last frame
  double mouse_dx = 0.0, mouse_dy = 0.0;              // px, while the right button is held (orbit)
  double scroll = 0.0;                                // wheel clicks since the last frame
  // a gamepad, when one is connected: left stick (x, y), triggers (up, down), button A = deadman
  bool gamepad = false;
  double stick_x = 0.0, stick_y = 0.0, lift = 0.0;
  bool gamepad_deadman = false;
  bool Down(Key k) const { return down[static_cast<int>(k)]; }
  bool Pressed(Key k) const { return pressed[static_cast<int>(k)]; }
};

class Platform {
 public:
  virtual ~Platform() = default;
  virtual bool ShouldClose() = 0;
  // Polls events; the ImGui platform backend's new frame.
  virtual void BeginFrame(InputState* input) = 0;
  virtual void EndFrame() = 0;  // swaps
  virtual void FramebufferSize(int* width, int* height) = 0;
  virtual double Time() = 0;    // s, wall clock
  // An injected key event (tests, --inject): applied at the next BeginFrame as if typed.
  virtual void Inject(Key key, bool down) = 0;
  virtual std::string Describe() = 0;  // e.g. "GLFW 3.3.8 X11, GL 4.5 llvmpipe"
  // The window's GL context for a headset's session to share (GLX on X11); false when it cannot.
  virtual bool XrBinding(xr::GraphicsBinding* binding, std::string* why) {
    *why = "this platform has no GL context to share with OpenXR";
    (void)binding;
    return false;
  }
};

// A GLFW window (throws std::runtime_error when there is no display or no GL 3.3 core).
std::unique_ptr<Platform> MakeGlfwPlatform(int width, int height, const std::string& title);

}  // namespace avt::app
