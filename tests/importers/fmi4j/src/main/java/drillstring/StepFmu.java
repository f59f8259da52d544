package drillstring;

import java.io.File;
import java.io.PrintStream;

import no.ntnu.ihb.fmi4j.importer.fmi2.CoSimulationSlave;
import no.ntnu.ihb.fmi4j.importer.fmi2.Fmu;

/**
 * Steps an FMI 2.0 co-simulation FMU with FMI4j and prints one line per communication
 * point: t, then the Real outputs and the Boolean outputs, as exact hex doubles.
 *
 * Usage: StepFmu FMU STEPS STEP_SIZE "vr,vr,..." "vr,..." ["vr=v0:v1:period,..."]
 * The last argument gives square-wave inputs: v0 in the first half of each period
 * (in steps), v1 in the second; plain arithmetic, so every importer feeds the same
 * doubles.
 */
public final class StepFmu {
    private static long[] refs(String list) {
        if (list.isEmpty()) return new long[0];
        String[] parts = list.split(",");
        long[] out = new long[parts.length];
        for (int i = 0; i < parts.length; i++) out[i] = Long.parseLong(parts[i]);
        return out;
    }

    public static void main(String[] args) throws Exception {
        File path = new File(args[0]);
        int steps = Integer.parseInt(args[1]);
        double h = Double.parseDouble(args[2]);
        long[] reals = refs(args[3]);
        long[] bools = refs(args[4]);
        String[] inputs = args.length > 5 && !args[5].isEmpty() ? args[5].split(",") : new String[0];
        long[] inVr = new long[inputs.length];
        double[][] wave = new double[inputs.length][3];
        for (int i = 0; i < inputs.length; i++) {
            String[] kv = inputs[i].split("=");
            String[] v = kv[1].split(":");
            inVr[i] = Long.parseLong(kv[0]);
            wave[i][0] = Double.parseDouble(v[0]);
            wave[i][1] = Double.parseDouble(v[1]);
            wave[i][2] = Double.parseDouble(v[2]);
        }
        PrintStream out = new PrintStream(System.out, false, "US-ASCII");
        try (Fmu fmu = Fmu.from(path)) {
            CoSimulationSlave slave = fmu.asCoSimulationFmu().newInstance("fmi4j");
            if (!slave.simpleSetup()) throw new IllegalStateException("setup failed: " + slave.getLastStatus());
            double[] r = new double[reals.length];
            boolean[] b = new boolean[bools.length];
            double[] u = new double[inputs.length];
            double t = 0.0;
            for (int k = 0; k <= steps; k++) {
                if (k > 0) {
                    for (int i = 0; i < inputs.length; i++) {
                        long period = (long) wave[i][2];
                        u[i] = ((k - 1) % period) < period / 2 ? wave[i][0] : wave[i][1];
                    }
                    if (inputs.length > 0) slave.writeReal(inVr, u);
                    if (!slave.doStep(t, h)) throw new IllegalStateException("doStep failed at t = " + t);
                    t += h;
                }
                slave.readReal(reals, r);
                slave.readBoolean(bools, b);
                StringBuilder line = new StringBuilder(Double.toHexString(t));
                for (double x : r) line.append(',').append(Double.toHexString(x));
                for (boolean x : b) line.append(',').append(x ? 1 : 0);
                out.println(line);
            }
            slave.terminate();
            slave.close();
        }
        out.flush();
    }
}
