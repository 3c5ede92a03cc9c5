/* aar_standby_law: an FMI 2.0 co-simulation FMU of a minimal guidance law, to fly in the
 * guidance's place (README.md): it takes the probe from where it starts to a standby
 * point behind the drogue and holds it there; no docking attempts.
 *
 * Input (drogue frame D, m): the probe tip (ReceiverState.probe_d). At the first step it
 * remembers the probe's position p0; the reference is
 *   r(t) = s + (p0 - s) exp(-t / tau_s),   v_r(t) = -(p0 - s) exp(-t / tau_s) / tau_s,
 * s = (standby_x, standby_y, standby_z): a first-order approach with time constant
 * tau_s, the shape of the native guidance's standby leg without its phases. Outputs the
 * reference and its rate at the end of each step (t + h), phase 0 (standby), attempt 0.
 * Test hook: parameter phase_out, the phase reported (0 = PHASE_STANDBY; a value outside
 * the IDL's GuidancePhase must end the run). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2.h"

#define EXPORT __attribute__((visibility("default")))
#define GUID "{5c1f9b0e-7a2d-4e61-9c3b-aa55e0f20002}"

enum {
  VR_PROBE_X = 0, VR_PROBE_Y, VR_PROBE_Z,
  VR_REF_X = 10, VR_REF_Y, VR_REF_Z, VR_VEL_X, VR_VEL_Y, VR_VEL_Z, VR_PHASE, VR_ATTEMPT,
  VR_STANDBY_X = 30, VR_STANDBY_Y, VR_STANDBY_Z, VR_TAU_S, VR_PHASE_OUT
};

typedef struct {
  fmi2CallbackFunctions cb;
  double probe[3], standby[3], tau_s, p0[3], ref[3], vel[3];
  int have_p0, phase_out;
} Law;

static void outputs_at(Law* s, double t) {
  for (int i = 0; i < 3; ++i) {
    const double d = s->have_p0 ? s->p0[i] - s->standby[i] : 0.0;
    const double e = exp(-t / s->tau_s);
    s->ref[i] = s->standby[i] + d * e;
    s->vel[i] = -d * e / s->tau_s;
  }
}

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  (void)c, (void)on, (void)n, (void)cats;
  return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions* cb, fmi2Boolean visible, fmi2Boolean logging_on) {
  (void)visible, (void)logging_on, (void)resources;
  if (!cb || !cb->allocateMemory || !cb->freeMemory) return NULL;
  if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) {
    if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", "%s",
                               "aar_standby_law: co-simulation only, and the GUID must match");
    return NULL;
  }
  Law* s = (Law*)cb->allocateMemory(1, sizeof(Law));
  if (!s) return NULL;
  s->cb = *cb;
  s->standby[0] = -5.0;
  s->tau_s = 3.0;
  return s;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
  Law* s = (Law*)c;
  if (s) s->cb.freeMemory(s);
}
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0, fmi2Boolean d,
                                      fmi2Real e) {
  (void)c, (void)a, (void)b, (void)t0, (void)d, (void)e;
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Law* s = (Law*)c;
  if (!(s->tau_s > 0)) return fmi2Error;
  /* Before the first input: the reference is the standby point itself. */
  outputs_at(s, 0.0);
  return fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  ((Law*)c)->have_p0 = 0;
  return fmi2OK;
}

static double* slot(Law* s, fmi2ValueReference vr, int set) {
  if (vr <= VR_PROBE_Z) return &s->probe[vr];
  if (vr >= VR_STANDBY_X && vr <= VR_STANDBY_Z) return &s->standby[vr - VR_STANDBY_X];
  if (vr == VR_TAU_S) return &s->tau_s;
  if (set) return NULL;
  if (vr >= VR_REF_X && vr <= VR_REF_Z) return &s->ref[vr - VR_REF_X];
  if (vr >= VR_VEL_X && vr <= VR_VEL_Z) return &s->vel[vr - VR_VEL_X];
  return NULL;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  for (size_t i = 0; i < n; ++i) {
    double* p = slot((Law*)c, vr[i], 0);
    if (!p) return fmi2Error;
    v[i] = *p;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  for (size_t i = 0; i < n; ++i) {
    double* p = slot((Law*)c, vr[i], 1);
    if (!p) return fmi2Error;
    *p = v[i];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  Law* s = (Law*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] == VR_PHASE || vr[i] == VR_PHASE_OUT) v[i] = s->phase_out;
    else if (vr[i] == VR_ATTEMPT) v[i] = 0; /* no attempt */
    else return fmi2Error;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  Law* s = (Law*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != VR_PHASE_OUT) return fmi2Error;
    s->phase_out = v[i];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  (void)c, (void)vr, (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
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

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  (void)no_prior;
  Law* s = (Law*)c;
  if (!s->have_p0) {
    int finite = 1;
    for (int i = 0; i < 3; ++i) finite &= isfinite(s->probe[i]) != 0;
    if (finite) {
      for (int i = 0; i < 3; ++i) s->p0[i] = s->probe[i];
      s->have_p0 = 1;
    }
  }
  outputs_at(s, t + h);
  return fmi2OK;
}

/* The functions every FMI 2.0 co-simulation FMU exports that this one does not support. */
#include "fmi2_unsupported.h"
