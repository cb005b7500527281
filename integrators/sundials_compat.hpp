#pragma once
/// \file sundials_compat.hpp
/// The only place that knows which SUNDIALS major version rnsim is built against.
/// Debian 12 ships 6.4; 7.x changed three things used here:
///   - SUNContext_Create takes a SUNComm (SUN_COMM_NULL) instead of a void* communicator (NULL);
///   - CVODE errors go to the context's error-handler stack (SUNContext_PushErrHandler) instead of
///     a per-solver CVodeSetErrHandlerFn, and the default handler that prints to stderr must be
///     cleared;
///   - a stop time is removed with CVodeClearStopTime (6.4 has none: we move it to +-inf).
/// Private to integrators/: include it from .cpp files only.
#include <cmath>
#include <cstdio>

#include <cvodes/cvodes.h>
#include <ida/ida.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_logger.h>

#ifndef SUNDIALS_VERSION_MAJOR
#error "sundials_config.h does not define SUNDIALS_VERSION_MAJOR"
#endif
#if SUNDIALS_VERSION_MAJOR < 6
#error "rnsim needs SUNDIALS >= 6 (SUNContext)"
#endif

namespace rnsim::detail::sundials_compat {

/// Last error and warning CVODE reported, kept in fixed buffers so the handler never allocates.
struct MessageLog {
  char function[64] = {0};  // SUNDIALS function that reported the last error
  char error[512] = {0};    // message of the last error (negative code)
  char warning[512] = {0};  // message of the last warning (CV_WARNING)
  int code = 0;             // code of the last error

  void clear() noexcept {
    function[0] = error[0] = warning[0] = '\0';
    code = 0;
  }
  void store(int c, const char* func, const char* msg) noexcept {
    if (c < 0) {
      code = c;
      std::snprintf(function, sizeof(function), "%s", func ? func : "");
      std::snprintf(error, sizeof(error), "%s", msg ? msg : "");
    } else {
      std::snprintf(warning, sizeof(warning), "%s", msg ? msg : "");
    }
  }
};

/// SUNContext_Create without a communicator.
inline int createContext(SUNContext* ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return SUNContext_Create(SUN_COMM_NULL, ctx);
#else
  return SUNContext_Create(nullptr, ctx);
#endif
}

#if SUNDIALS_VERSION_MAJOR >= 7
// 7.x context error handler: store, never print
inline void storeMessage(int /*line*/, const char* func, const char* /*file*/, const char* msg,
                         SUNErrCode err_code, void* data, SUNContext /*ctx*/) noexcept {
  static_cast<MessageLog*>(data)->store(err_code, func, msg);
}
#else
// 6.x CVODE error handler: store, never print
inline void storeMessage(int error_code, const char* /*module*/, const char* function, char* msg,
                         void* data) noexcept {
  static_cast<MessageLog*>(data)->store(error_code, function, msg);
}
#endif

/// Routes CVODE's error and warning messages into log instead of stderr. Returns a SUNDIALS flag.
inline int installErrorHandler(SUNContext ctx, void* cvode_mem, MessageLog* log) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)cvode_mem;
  // warnings go through the logger in 7.x: send them nowhere
  SUNLogger logger = nullptr;
  int flag = SUNContext_GetLogger(ctx, &logger);
  if (flag == 0 && logger != nullptr) flag = SUNLogger_SetWarningFilename(logger, "");
  if (flag != 0) return flag;
  flag = SUNContext_ClearErrHandlers(ctx);
  if (flag != 0) return flag;
  return SUNContext_PushErrHandler(ctx, storeMessage, log);
#else
  (void)ctx;
  return CVodeSetErrHandlerFn(cvode_mem, storeMessage, log);
#endif
}

/// The same for IDA (ida_integrator.cpp).
inline int installIdaErrorHandler(SUNContext ctx, void* ida_mem, MessageLog* log) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return installErrorHandler(ctx, ida_mem, log);
#else
  (void)ctx;
  return IDASetErrHandlerFn(ida_mem, storeMessage, log);
#endif
}

/// Removes a stop time. direction (+1 forward, -1 backward) is only used by 6.x, which has no
/// CVodeClearStopTime: there the stop time is moved to direction * inf, which CVODE never reaches.
inline int clearStopTime(void* cvode_mem, double direction) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)direction;
  return CVodeClearStopTime(cvode_mem);
#else
  return CVodeSetStopTime(cvode_mem, std::copysign(INFINITY, direction));
#endif
}

/// The same for IDA.
inline int clearIdaStopTime(void* ida_mem, double direction) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)direction;
  return IDAClearStopTime(ida_mem);
#else
  return IDASetStopTime(ida_mem, std::copysign(INFINITY, direction));
#endif
}

}  // namespace rnsim::detail::sundials_compat

namespace rnsim {
namespace sundials_compat = detail::sundials_compat;  // (an alias is no symbol: what is exported is detail)
}  // namespace rnsim
