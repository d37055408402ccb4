// Opens and closes a connection to $DISPLAY the given number of times, as VTK does for each render
// window, and prints how many opens failed; exits non-zero if any did. ReportStageTest runs it under
// pipelines/with-display.sh: an X server that resets itself after its last client leaves drops the
// connections that arrive during the reset (about 2% of them here), and VTK then aborts with
// "bad X server connection".
//   ReconnectToDisplay 300
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const int connections = argc > 1 ? std::atoi(argv[1]) : 300;
  int failed = 0;
  for (int i = 0; i < connections; ++i) {
    Display* display = XOpenDisplay(nullptr);
    if (!display) {
      ++failed;
      continue;
    }
    XCloseDisplay(display);
  }
  std::printf("%d of %d connections failed\n", failed, connections);
  return failed == 0 ? 0 : 1;
}
