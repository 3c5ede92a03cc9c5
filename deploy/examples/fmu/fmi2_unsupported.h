/* fmi2_unsupported.h: the FMI 2.0 co-simulation functions that the example FMUs export
 * but do not support (FMU state, directional and input/output derivatives, asynchronous
 * steps, status queries), shared by sensor_law.c and standby_law.c. Included once, at
 * the end of an FMU's single translation unit, after fmi2.h and the EXPORT macro. */
#ifndef AAR_FMI2_UNSUPPORTED_H
#define AAR_FMI2_UNSUPPORTED_H

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* st) { (void)c, (void)st; return fmi2Error; }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate st) { (void)c, (void)st; return fmi2Error; }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* st) { (void)c, (void)st; return fmi2Error; }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate st, size_t* n) {
  (void)c, (void)st, (void)n;
  return fmi2Error;
}
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate st, fmi2Byte b[], size_t n) {
  (void)c, (void)st, (void)b, (void)n;
  return fmi2Error;
}
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate* st) {
  (void)c, (void)b, (void)n, (void)st;
  return fmi2Error;
}
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference k[], size_t nk, const fmi2Real dk[],
                                               fmi2Real du[]) {
  (void)c, (void)u, (void)nu, (void)k, (void)nk, (void)dk, (void)du;
  return fmi2Error;
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer order[], const fmi2Real v[]) {
  (void)c, (void)vr, (void)n, (void)order, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                               const fmi2Integer order[], fmi2Real v[]) {
  (void)c, (void)vr, (void)n, (void)order, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status* v) {
  (void)c, (void)k, (void)v;
  return fmi2Discard;
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real* v) {
  (void)c, (void)k, (void)v;
  return fmi2Discard;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer* v) {
  (void)c, (void)k, (void)v;
  return fmi2Discard;
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean* v) {
  (void)c, (void)k, (void)v;
  return fmi2Discard;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String* v) {
  (void)c, (void)k, (void)v;
  return fmi2Discard;
}

#endif
