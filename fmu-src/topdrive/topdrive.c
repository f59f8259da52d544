/* TopDrive: speed controller + motor of a top drive, for the Drillstring FMU's torque mode.
 *
 * A sampled controller, no ODEs: at each communication step it reads the set
 * point and the measured surface speed and torque at the step's start, computes
 * its torque command, and moves the motor torque towards it within the rate and
 * torque limits; the table torque at the step's end (drive_torque) is what the
 * Drillstring FMU applies over the next step.  The drive's inertia and damping
 * are the Drillstring's (drive_inertia is given out as a calculated parameter).
 *
 * The operations are those of the Python classes in python-harness/drillsim/
 * components.py (PIController, ZTorque, ConstantTorque, Drive), in the same
 * order, so the two give the same numbers. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2/instance.h"
#include "fmi2/serialize.h"

typedef struct {
    double integral; /* PI: ki * integral of the speed error [N.m] */
    double lowpass;  /* Z-Torque: low-passed surface torque [N.m] */
    double motor;    /* motor torque [N.m] */
} TopDrive;

static double clamp(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

static double torque_limit(const Instance *inst) { return V(inst, gear_ratio) * V(inst, motor_torque_limit); }

static int topdrive_validate(Instance *inst)
{
    int bad = 0;
    bad |= instance_require(inst, V(inst, gear_ratio) > 0, "gear_ratio = %g: must be > 0", V(inst, gear_ratio));
    bad |= instance_require(inst, V(inst, motor_torque_limit) > 0, "motor_torque_limit = %g N.m: must be > 0",
                            V(inst, motor_torque_limit));
    bad |= instance_require(inst, V(inst, motor_torque_rate_limit) > 0,
                            "motor_torque_rate_limit = %g N.m/s: must be > 0", V(inst, motor_torque_rate_limit));
    bad |= instance_require(
        inst, V(inst, table_inertia) + V(inst, gear_ratio) * V(inst, gear_ratio) * V(inst, motor_inertia) > 0,
        "table_inertia = %g kg.m2 with motor_inertia = %g kg.m2: the referred inertia must be > 0",
        V(inst, table_inertia), V(inst, motor_inertia));
    if (V(inst, controller) == ControllerKind_z_torque)
        bad |= instance_require(inst, V(inst, impedance) > 0, "impedance = %g N.m.s/rad: must be > 0 for z_torque",
                                V(inst, impedance));
    return bad;
}

static void fill(Instance *inst, const TopDrive *m, double command, double reference)
{
    V(inst, drive_torque) = V(inst, gear_ratio) * m->motor;
    V(inst, motor_torque) = m->motor;
    V(inst, torque_command) = command;
    V(inst, speed_reference) = reference;
}

static int topdrive_create(Instance *inst, void **model)
{
    TopDrive *m = (TopDrive *)calloc(1, sizeof *m);
    double t0 = V(inst, initial_torque), limit = torque_limit(inst);
    int pi = V(inst, controller) != ControllerKind_constant_torque;
    if (!m) return 1;
    *model = m;
    m->integral = clamp(t0, -limit, limit);
    m->lowpass = V(inst, surface_torque);
    m->motor = clamp(t0 / V(inst, gear_ratio), -V(inst, motor_torque_limit), V(inst, motor_torque_limit));
    V(inst, drive_inertia) = V(inst, table_inertia) +
                             V(inst, gear_ratio) * V(inst, gear_ratio) * V(inst, motor_inertia);
    V(inst, table_torque_limit) = limit;
    fill(inst, m, pi ? t0 : V(inst, constant_torque), pi ? V(inst, speed_setpoint) : 0.0);
    return 0;
}

/* command = kp e + integral; the integral advances by ki e h, clamped (anti-windup) */
static double pi_command(Instance *inst, TopDrive *m, double reference, double speed, double h)
{
    double error = reference - speed, limit = torque_limit(inst);
    double command = V(inst, kp) * error + m->integral;
    m->integral = clamp(m->integral + V(inst, ki) * error * h, -limit, limit);
    return command;
}

static int topdrive_step(Instance *inst, void *model, double t_end)
{
    TopDrive *m = (TopDrive *)model;
    double h = t_end - inst->time;
    double setpoint = V(inst, speed_setpoint), speed = V(inst, surface_speed), torque = V(inst, surface_torque);
    double command, reference, target, change, motor;
    switch ((int)V(inst, controller)) {
    case ControllerKind_constant_torque:
        command = V(inst, constant_torque);
        reference = 0.0;
        break;
    case ControllerKind_z_torque: {
        /* the top looks like more pipe: slow down by the torque wave over Z */
        double highpass = torque - m->lowpass, floor = V(inst, min_speed_fraction) * setpoint;
        m->lowpass = m->lowpass + V(inst, torque_highpass) * h * (torque - m->lowpass);
        reference = setpoint - highpass / V(inst, impedance);
        reference = setpoint >= 0 ? fmax(reference, floor) : fmin(reference, floor);
        command = pi_command(inst, m, reference, speed, h);
        break;
    }
    default: /* stiff_pi, soft_torque: the same law, different gains */
        reference = setpoint;
        command = pi_command(inst, m, reference, speed, h);
        break;
    }
    target = command / V(inst, gear_ratio);
    change = V(inst, motor_torque_rate_limit) * h;
    motor = m->motor + clamp(target - m->motor, -change, change);
    m->motor = clamp(motor, -V(inst, motor_torque_limit), V(inst, motor_torque_limit));
    fill(inst, m, command, reference);
    return 0;
}

#define TOPDRIVE_STATE_VERSION 1L

static int topdrive_save(Instance *inst, void *model, Writer *w)
{
    const TopDrive *m = (const TopDrive *)model;
    (void)inst;
    put_int(w, TOPDRIVE_STATE_VERSION);
    put_double(w, m->integral);
    put_double(w, m->lowpass);
    put_double(w, m->motor);
    return w->failed;
}

static int topdrive_restore(Instance *inst, void *model, Reader *r)
{
    TopDrive *m = (TopDrive *)model;
    if (get_int(r) != TOPDRIVE_STATE_VERSION) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "topdrive: the state was saved in another state version");
        return 1;
    }
    m->integral = get_double(r);
    m->lowpass = get_double(r);
    m->motor = get_double(r);
    return r->failed;
}

static void topdrive_free(void *model) { free(model); }

const ModelOps TOPDRIVE_MODEL = {
    .name = "topdrive",
    .validate = topdrive_validate,
    .create = topdrive_create,
    .step = topdrive_step,
    .lazy_output = NULL,
    .save = topdrive_save,
    .restore = topdrive_restore,
    .log_statistics = NULL,
    .free = topdrive_free,
};
