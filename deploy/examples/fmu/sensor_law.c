/* aar_sensor_law: an FMI 2.0 co-simulation FMU implementing the noise-free law of the
 * aarsim vision sensor (services/sensor/model/vision_sensor.h), to fly in a sensor's
 * place (deploy/examples/fmu/README.md).
 *
 * Inputs at the communication point t (drogue frame D, m): the true probe tip and drogue
 * centre. The camera images the scene at t_n = n / rate_hz; an image is delivered
 * latency_s later; the scene at t_n is the truth linearly interpolated between the
 * inputs received so far (clamped to the newest). In view when the range
 * z = Delta x + camera_setback_m is in [min_range_m, max_range_m] and the lateral angle
 * atan2(hypot(Delta y, Delta z), z) is at most fov_deg / 2. A delivered image is held;
 * it is valid while its age at t + h is at most latency_s + hold_s; fresh in the step it
 * was delivered. Noise-free: relative = drogue - probe exactly, sigma = 0, the probe
 * position is the true one. Non-finite inputs (a lost receiver, idl/PROTOCOL.md): no
 * measurement (valid = false, measured_time = t, everything else 0).
 *
 * Test hooks (parameters): fail_at_t >= 0 makes fmi2DoStep return fail_status (3 =
 * fmi2Error, 2 = fmi2Discard, 4 = fmi2Fatal) in the step that reaches past fail_at_t;
 * crash_at_t >= 0 makes it raise SIGSEGV there (a crashing FMU).
 *
 * The arithmetic is the native sensor's, operation for operation (compile with
 * -ffp-contract=off, as aarsim does), so both give the same bits. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fmi2.h"

#define EXPORT __attribute__((visibility("default")))

enum {
  /* inputs */
  VR_PROBE_X = 0, VR_PROBE_Y, VR_PROBE_Z, VR_DROGUE_X, VR_DROGUE_Y, VR_DROGUE_Z,
  /* outputs */
  VR_VALID = 10, VR_FRESH, VR_MEASURED_TIME, VR_REL_X, VR_REL_Y, VR_REL_Z, VR_SIGMA_X, VR_SIGMA_Y, VR_SIGMA_Z,
  VR_NAV_PROBE_X, VR_NAV_PROBE_Y, VR_NAV_PROBE_Z, VR_NAV_DROGUE_X, VR_NAV_DROGUE_Y, VR_NAV_DROGUE_Z,
  /* parameters */
  VR_RATE_HZ = 30, VR_LATENCY_S, VR_HOLD_S, VR_SETBACK_M, VR_MIN_RANGE_M, VR_MAX_RANGE_M, VR_FOV_DEG,
  VR_FAIL_AT_T, VR_CRASH_AT_T, VR_FAIL_STATUS
};

#define GUID "{5c1f9b0e-7a2d-4e61-9c3b-aa55e0f20001}"
#define PI 3.14159265358979323846
#define TIME_EPS 1e-9

typedef struct {
  double t, probe[3], drogue[3];
} Truth;

typedef struct {
  int valid;
  double measured_time, rel[3], probe[3], drogue[3];
} Held;

typedef struct {
  fmi2CallbackFunctions cb;
  char* name;
  int logging_on;
  /* parameters */
  double rate_hz, latency_s, hold_s, setback_m, min_range_m, max_range_m, fov_deg, fail_at_t, crash_at_t;
  int fail_status;
  /* inputs */
  double in[6];
  /* outputs */
  int out_valid, out_fresh;
  double out_measured_time, out_rel[3], out_probe[3], out_drogue[3];
  /* state */
  Truth* hist;
  size_t hist_start, hist_size, hist_cap;
  long long next_image;
  Held held;
  int have_held;
} Sensor;

static void logmsg(Sensor* s, fmi2Status st, const char* cat, const char* fmt, const char* arg) {
  if (s->cb.logger && (s->logging_on || st >= fmi2Error)) s->cb.logger(s->cb.componentEnvironment, s->name, st, cat, fmt, arg);
}

static void set_defaults(Sensor* s) {
  s->rate_hz = 30.0;
  s->latency_s = 0.05;
  s->hold_s = 0.2;
  s->setback_m = 1.36;
  s->min_range_m = 0.3;
  s->max_range_m = 50.0;
  s->fov_deg = 90.0;
  s->fail_at_t = -1.0;
  s->crash_at_t = -1.0;
  s->fail_status = fmi2Error;
}

static void clear_outputs(Sensor* s) {
  s->out_valid = s->out_fresh = 0;
  s->out_measured_time = 0.0;
  for (int i = 0; i < 3; ++i) s->out_rel[i] = s->out_probe[i] = s->out_drogue[i] = 0.0;
}

/* "file:///abs/path" or "file:/abs/path", percent-decoded; 0 on anything else. */
static int uri_to_path(const char* uri, char* out, size_t n) {
  const char* p;
  if (strncmp(uri, "file:///", 8) == 0) p = uri + 7;
  else if (strncmp(uri, "file:/", 6) == 0) p = uri + 5;
  else return 0;
  size_t k = 0;
  for (; *p && k + 1 < n; ++p) {
    if (*p == '%' && p[1] && p[2]) {
      char hex[3] = {p[1], p[2], 0};
      out[k++] = (char)strtol(hex, NULL, 16);
      p += 2;
    } else {
      out[k++] = *p;
    }
  }
  out[k] = 0;
  return 1;
}

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  (void)n;
  (void)cats;
  ((Sensor*)c)->logging_on = on;
  return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions* cb, fmi2Boolean visible, fmi2Boolean logging_on) {
  (void)visible;
  if (!cb || !cb->allocateMemory || !cb->freeMemory) return NULL;
  Sensor* s = (Sensor*)cb->allocateMemory(1, sizeof(Sensor));
  if (!s) return NULL;
  s->cb = *cb;
  s->logging_on = logging_on;
  s->name = (char*)cb->allocateMemory(strlen(name ? name : "") + 1, 1);
  strcpy(s->name, name ? name : "");
  set_defaults(s);
  clear_outputs(s);
  if (type != fmi2CoSimulation) {
    logmsg(s, fmi2Error, "logStatusError", "%s", "aar_sensor_law is a co-simulation FMU only");
    goto fail;
  }
  if (!guid || strcmp(guid, GUID) != 0) {
    logmsg(s, fmi2Error, "logStatusError", "GUID %s does not match this binary's", guid ? guid : "(null)");
    goto fail;
  }
  /* The resources folder, as the importer must pass it: a file: URI of an existing
   * folder holding this FMU's README.txt. */
  char dir[4096], readme[4200];
  struct stat st;
  if (!resources || !uri_to_path(resources, dir, sizeof dir)) {
    logmsg(s, fmi2Error, "logStatusError", "fmuResourceLocation '%s' is not a file: URI", resources ? resources : "");
    goto fail;
  }
  snprintf(readme, sizeof readme, "%s/README.txt", dir);
  if (stat(readme, &st) != 0) {
    logmsg(s, fmi2Error, "logStatusError", "no README.txt in the resources folder %s", dir);
    goto fail;
  }
  logmsg(s, fmi2OK, "logAll", "resources folder %s", dir);
  return s;
fail:
  cb->freeMemory(s->name);
  cb->freeMemory(s);
  return NULL;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
  Sensor* s = (Sensor*)c;
  if (!s) return;
  fmi2CallbackFreeMemory f = s->cb.freeMemory;
  if (s->hist) f(s->hist);
  f(s->name);
  f(s);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stop_defined, fmi2Real stop) {
  (void)c, (void)tol_defined, (void)tol, (void)start, (void)stop_defined, (void)stop;
  return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  (void)c;
  return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Sensor* s = (Sensor*)c;
  if (!(s->rate_hz > 0) || s->latency_s < 0 || s->latency_s > 1 || s->hold_s < 0 || s->min_range_m < 0 ||
      !(s->max_range_m > s->min_range_m) || !(s->fov_deg > 0 && s->fov_deg < 180)) {
    logmsg(s, fmi2Error, "logStatusError", "%s",
           "parameters out of range (rate_hz > 0, latency_s in [0, 1], hold_s >= 0, "
           "0 <= min_range_m < max_range_m, fov_deg in (0, 180))");
    return fmi2Error;
  }
  clear_outputs(s);
  return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  (void)c;
  return fmi2OK;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  Sensor* s = (Sensor*)c;
  set_defaults(s);
  clear_outputs(s);
  s->hist_start = s->hist_size = 0;
  s->next_image = 0;
  s->have_held = 0;
  return fmi2OK;
}

static double* real_slot(Sensor* s, fmi2ValueReference vr, int* writable) {
  *writable = 1;
  switch (vr) {
    case VR_PROBE_X: case VR_PROBE_Y: case VR_PROBE_Z: case VR_DROGUE_X: case VR_DROGUE_Y: case VR_DROGUE_Z:
      return &s->in[vr - VR_PROBE_X];
    case VR_RATE_HZ: return &s->rate_hz;
    case VR_LATENCY_S: return &s->latency_s;
    case VR_HOLD_S: return &s->hold_s;
    case VR_SETBACK_M: return &s->setback_m;
    case VR_MIN_RANGE_M: return &s->min_range_m;
    case VR_MAX_RANGE_M: return &s->max_range_m;
    case VR_FOV_DEG: return &s->fov_deg;
    case VR_FAIL_AT_T: return &s->fail_at_t;
    case VR_CRASH_AT_T: return &s->crash_at_t;
  }
  *writable = 0;
  switch (vr) {
    case VR_MEASURED_TIME: return &s->out_measured_time;
    case VR_REL_X: case VR_REL_Y: case VR_REL_Z: return &s->out_rel[vr - VR_REL_X];
    case VR_NAV_PROBE_X: case VR_NAV_PROBE_Y: case VR_NAV_PROBE_Z: return &s->out_probe[vr - VR_NAV_PROBE_X];
    case VR_NAV_DROGUE_X: case VR_NAV_DROGUE_Y: case VR_NAV_DROGUE_Z: return &s->out_drogue[vr - VR_NAV_DROGUE_X];
  }
  return NULL;
}

static const double zero = 0.0;

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  Sensor* s = (Sensor*)c;
  for (size_t i = 0; i < n; ++i) {
    int w;
    if (vr[i] == VR_SIGMA_X || vr[i] == VR_SIGMA_Y || vr[i] == VR_SIGMA_Z) {
      v[i] = zero; /* noise-free */
      continue;
    }
    double* p = real_slot(s, vr[i], &w);
    if (!p) return fmi2Error;
    v[i] = *p;
  }
  return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  Sensor* s = (Sensor*)c;
  for (size_t i = 0; i < n; ++i) {
    int w;
    double* p = real_slot(s, vr[i], &w);
    if (!p || !w) return fmi2Error;
    *p = v[i];
  }
  return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  Sensor* s = (Sensor*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != VR_FAIL_STATUS) return fmi2Error;
    v[i] = s->fail_status;
  }
  return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  Sensor* s = (Sensor*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != VR_FAIL_STATUS || v[i] < fmi2Discard || v[i] > fmi2Fatal) return fmi2Error;
    s->fail_status = v[i];
  }
  return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  Sensor* s = (Sensor*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] == VR_VALID) v[i] = s->out_valid;
    else if (vr[i] == VR_FRESH) v[i] = s->out_fresh;
    else return fmi2Error;
  }
  return fmi2OK;
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  (void)c, (void)vr, (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  (void)c, (void)vr, (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  (void)c, (void)vr, (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}

static const Truth* hist_at(const Sensor* s, size_t i) { return &s->hist[s->hist_start + i]; }

static int hist_push(Sensor* s, double t, const double* in) {
  if (s->hist_start + s->hist_size == s->hist_cap) {
    if (s->hist_start > 0) {
      memmove(s->hist, s->hist + s->hist_start, s->hist_size * sizeof(Truth));
      s->hist_start = 0;
    } else {
      size_t cap = s->hist_cap ? 2 * s->hist_cap : 64;
      Truth* h = (Truth*)s->cb.allocateMemory(cap, sizeof(Truth));
      if (!h) return 0;
      if (s->hist) {
        memcpy(h, s->hist, s->hist_size * sizeof(Truth));
        s->cb.freeMemory(s->hist);
      }
      s->hist = h;
      s->hist_cap = cap;
    }
  }
  Truth* e = &s->hist[s->hist_start + s->hist_size++];
  e->t = t;
  for (int i = 0; i < 3; ++i) e->probe[i] = in[i], e->drogue[i] = in[3 + i];
  return 1;
}

/* The scene at t: linear interpolation of the truths, clamped at both ends. */
static void scene_at(const Sensor* s, double t, double* probe, double* drogue) {
  const Truth* f = hist_at(s, 0);
  const Truth* b = hist_at(s, s->hist_size - 1);
  if (t <= f->t || t >= b->t) {
    const Truth* e = t <= f->t ? f : b;
    for (int i = 0; i < 3; ++i) probe[i] = e->probe[i], drogue[i] = e->drogue[i];
    return;
  }
  for (size_t k = 1; k < s->hist_size; ++k) {
    const Truth* hb = hist_at(s, k);
    if (hb->t >= t) {
      const Truth* ha = hist_at(s, k - 1);
      const double w = (t - ha->t) / (hb->t - ha->t);
      for (int i = 0; i < 3; ++i) {
        probe[i] = ha->probe[i] + w * (hb->probe[i] - ha->probe[i]);
        drogue[i] = ha->drogue[i] + w * (hb->drogue[i] - ha->drogue[i]);
      }
      return;
    }
  }
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_prior) {
  (void)no_set_prior;
  Sensor* s = (Sensor*)c;
  const double t_out = t + h;
  if (s->crash_at_t >= 0 && t_out > s->crash_at_t) {
    logmsg(s, fmi2Fatal, "logStatusFatal", "%s", "crash_at_t reached: raising SIGSEGV (test hook)");
    raise(SIGSEGV);
  }
  if (s->fail_at_t >= 0 && t_out > s->fail_at_t) {
    logmsg(s, (fmi2Status)s->fail_status, "logStatusError", "%s", "fail_at_t reached: failing this step (test hook)");
    return (fmi2Status)s->fail_status;
  }
  int finite = 1;
  for (int i = 0; i < 6; ++i) finite &= isfinite(s->in[i]) != 0;
  if (!finite) {
    /* A lost receiver: no camera to measure with. */
    clear_outputs(s);
    s->out_measured_time = t;
    return fmi2OK;
  }
  if (s->hist_size > 0 && !(t > hist_at(s, s->hist_size - 1)->t)) {
    logmsg(s, fmi2Error, "logStatusError", "%s", "communication points must increase");
    return fmi2Error;
  }
  if (!hist_push(s, t, s->in)) return fmi2Fatal;

  const double period = 1.0 / s->rate_hz;
  const double half_fov = 0.5 * s->fov_deg * PI / 180.0;
  int fresh = 0;
  while ((double)s->next_image * period + s->latency_s <= t_out + TIME_EPS) {
    const double t_img = (double)s->next_image * period;
    ++s->next_image;
    double probe[3], drogue[3], rel[3];
    scene_at(s, t_img, probe, drogue);
    for (int i = 0; i < 3; ++i) rel[i] = drogue[i] - probe[i];
    const double z = rel[0] + s->setback_m;
    const double lateral = atan2(hypot(rel[1], rel[2]), z < 1e-9 ? 1e-9 : z);
    const int in_view = z >= s->min_range_m && z <= s->max_range_m && lateral <= half_fov;
    if (!in_view) continue;
    s->held.valid = 1;
    s->held.measured_time = t_img;
    for (int i = 0; i < 3; ++i) {
      s->held.rel[i] = rel[i] + 0.0; /* the native sensor adds sigma * noise = +0 here */
      s->held.probe[i] = probe[i] + 0.0;
      s->held.drogue[i] = s->held.probe[i] + s->held.rel[i];
    }
    s->have_held = 1;
    fresh = 1;
  }
  /* Forget truths no image can need any more (keep the bracket of the next image). */
  const double next_t = (double)s->next_image * period;
  while (s->hist_size > 2 && hist_at(s, 1)->t <= next_t) ++s->hist_start, --s->hist_size;

  clear_outputs(s);
  if (s->have_held) {
    s->out_valid = (t_out - s->held.measured_time) <= s->latency_s + s->hold_s + TIME_EPS;
    s->out_measured_time = s->held.measured_time;
    for (int i = 0; i < 3; ++i)
      s->out_rel[i] = s->held.rel[i], s->out_probe[i] = s->held.probe[i], s->out_drogue[i] = s->held.drogue[i];
  }
  s->out_fresh = fresh;
  return fmi2OK;
}

/* The functions every FMI 2.0 co-simulation FMU exports that this one does not support. */
#include "fmi2_unsupported.h"
