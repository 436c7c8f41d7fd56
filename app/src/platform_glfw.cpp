// The GLFW platform: the only file of the application that includes GLFW.
// (ours first: Eigen before X11's headers, whose macros — Success, None — clash with it)
#include "avt/app/platform.h"

#include <epoxy/gl.h>
#include <epoxy/glx.h>
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#define GLFW_EXPOSE_NATIVE_GLX
#include <GLFW/glfw3native.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>

#include <cstring>
#include <stdexcept>
#include <utility>

namespace avt::app {

namespace {

const int kGlfwKeys[static_cast<int>(Key::kCount)] = {
    GLFW_KEY_W, GLFW_KEY_S, GLFW_KEY_A, GLFW_KEY_D, GLFW_KEY_R, GLFW_KEY_F, GLFW_KEY_SPACE, GLFW_KEY_EQUAL,
    GLFW_KEY_MINUS, GLFW_KEY_1, GLFW_KEY_2, GLFW_KEY_3, GLFW_KEY_V, GLFW_KEY_ESCAPE, GLFW_KEY_BACKSPACE, GLFW_KEY_C};

class GlfwPlatform final : public Platform {
 public:
  GlfwPlatform(int width, int height, const std::string& title) {
    glfwSetErrorCallback([](int, const char* text) { last_error_ = text; });
    if (!glfwInit()) throw std::runtime_error("no desktop window: " + last_error_ + " (is DISPLAY set?)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw std::runtime_error("no desktop window: " + last_error_);
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    glfwSetScrollCallback(window_, [](GLFWwindow*, double, double y) { scroll_ += y; });
    ImGui::CreateContext();
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
  }
  ~GlfwPlatform() override {
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  bool ShouldClose() override { return glfwWindowShouldClose(window_); }
  void BeginFrame(InputState* in) override {
    glfwPollEvents();
    const bool typing = ImGui::GetIO().WantCaptureKeyboard;
    for (int k = 0; k < static_cast<int>(Key::kCount); ++k) {
      const bool down = (!typing && glfwGetKey(window_, kGlfwKeys[k]) == GLFW_PRESS) || injected_[k];
      in->pressed[k] = down && !in->down[k];
      in->down[k] = down;
    }
    double x, y;
    glfwGetCursorPos(window_, &x, &y);
    const bool orbit = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS &&
                       !ImGui::GetIO().WantCaptureMouse;
    in->mouse_dx = orbit && have_cursor_ ? x - cursor_x_ : 0.0;
    in->mouse_dy = orbit && have_cursor_ ? y - cursor_y_ : 0.0;
    cursor_x_ = x;
    cursor_y_ = y;
    have_cursor_ = true;
    in->scroll = ImGui::GetIO().WantCaptureMouse ? 0.0 : std::exchange(scroll_, 0.0);
    GLFWgamepadstate pad;
    in->gamepad = glfwJoystickIsGamepad(GLFW_JOYSTICK_1) && glfwGetGamepadState(GLFW_JOYSTICK_1, &pad);
    if (in->gamepad) {
      auto dead = [](float v) { return std::abs(v) < 0.15f ? 0.0 : static_cast<double>(v); };
      in->stick_x = dead(pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X]);
      in->stick_y = -dead(pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y]);
      in->lift = 0.5 * (pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_TRIGGER] - pad.axes[GLFW_GAMEPAD_AXIS_LEFT_TRIGGER]);
      in->gamepad_deadman = pad.buttons[GLFW_GAMEPAD_BUTTON_A] == GLFW_PRESS;
    }
    ImGui_ImplGlfw_NewFrame();
  }
  void EndFrame() override { glfwSwapBuffers(window_); }
  void FramebufferSize(int* w, int* h) override { glfwGetFramebufferSize(window_, w, h); }
  double Time() override { return glfwGetTime(); }
  void Inject(Key key, bool down) override { injected_[static_cast<int>(key)] = down; }
  std::string Describe() override {
    return std::string("GLFW ") + glfwGetVersionString() + ", GL " + reinterpret_cast<const char*>(glGetString(GL_VERSION)) +
           " (" + reinterpret_cast<const char*>(glGetString(GL_RENDERER)) + ")";
  }
  bool XrBinding(xr::GraphicsBinding* b, std::string* why) override {
    Display* display = glfwGetX11Display();
    GLXContext context = display ? glfwGetGLXContext(window_) : nullptr;
    if (!display || !context) {
      *why = "the window's context is not a GLX one on X11 (OpenXR's GL binding here)";
      return false;
    }
    // the context's framebuffer configuration, found again by its id
    int id = 0;
    glXQueryContext(display, context, GLX_FBCONFIG_ID, &id);
    const int attributes[] = {GLX_FBCONFIG_ID, id, None};
    int n = 0;
    GLXFBConfig* configs = glXChooseFBConfig(display, DefaultScreen(display), attributes, &n);
    if (!configs || n < 1) {
      *why = "no GLX framebuffer configuration for the window's context";
      return false;
    }
    int visual = 0;
    glXGetFBConfigAttrib(display, configs[0], GLX_VISUAL_ID, &visual);
    b->api = xr::GraphicsApi::kGlx;
    b->x_display = display;
    b->glx_fb_config = configs[0];
    b->visual_id = static_cast<uint32_t>(visual);
    b->glx_drawable = glfwGetGLXWindow(window_);
    b->glx_context = context;
    XFree(configs);  // GLXFBConfig values are handles: they stay valid
    return true;
  }

 private:
  static inline std::string last_error_ = "GLFW could not start";
  static inline double scroll_ = 0.0;
  GLFWwindow* window_ = nullptr;
  bool injected_[static_cast<int>(Key::kCount)] = {};
  double cursor_x_ = 0.0, cursor_y_ = 0.0;
  bool have_cursor_ = false;
};

}  // namespace

std::unique_ptr<Platform> MakeGlfwPlatform(int width, int height, const std::string& title) {
  return std::make_unique<GlfwPlatform>(width, height, title);
}

}  // namespace avt::app
