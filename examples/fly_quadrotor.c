/* Flies the paper's initial PD gains rho0 on the default reference with both
 * rewards and prints the returns, how the flight ended and the worst tracking
 * error. Build: cc fly_quadrotor.c $(pkg-config --cflags --libs npgpe) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <npgpe.h>

static int check(npgpe_status s, const npgpe_quadrotor *q, const char *what)
{
    if (s != NPGPE_OK)
        fprintf(stderr, "%s: %s (%s)\n", what, npgpe_status_string(s), npgpe_quadrotor_last_error(q));
    return s != NPGPE_OK;
}

int main(void)
{
    const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6}; /* k_x k_y k_z k_phi k_theta k_psi */
    npgpe_quadrotor *q = NULL;
    if (npgpe_quadrotor_create(&q, NPGPE_DISTANCE_L1) != NPGPE_OK) {
        fprintf(stderr, "cannot create the quadrotor\n");
        return 1;
    }

    /* The whole flight, for the d1 return and the worst error. */
    size_t rows = 0;
    double d1 = 0.0, d2 = 0.0;
    if (check(npgpe_quadrotor_trajectory(q, rho0, NULL, 0, &rows, NULL), q, "size query"))
        return 1;
    double *traj = malloc(rows * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS * sizeof *traj);
    if (!traj || check(npgpe_quadrotor_trajectory(q, rho0, traj, rows, &rows, &d1), q, "flight"))
        return 1;
    npgpe_flight_outcome outcome;
    double flown;
    npgpe_quadrotor_last_flight(q, &outcome, &flown);

    if (check(npgpe_quadrotor_set_distance(q, NPGPE_DISTANCE_L2_SQUARED), q, "distance") ||
        check(npgpe_quadrotor_return(q, rho0, &d2), q, "flight"))
        return 1;

    double worst = 0.0;
    for (size_t j = 0; j < rows; ++j) {
        const double *row = traj + j * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS;
        for (int c = 0; c < 3; ++c)
            worst = fmax(worst, fabs(row[1 + c] - row[13 + c]));
    }
    printf("rho0 = [1, -1, 80, 0.8, 0.8, 1.6], %zu control steps of 0.01 s\n", rows - 1);
    printf("d1 return (sum of -|e|_1):   %.4f\n", d1);
    printf("d2 return (sum of -|e|_2^2): %.4f\n", d2);
    printf("flight %s after %.2f s, worst position error %.3f m\n",
           outcome == NPGPE_FLIGHT_COMPLETED ? "completed" : "diverged", flown, worst);
    free(traj);
    npgpe_quadrotor_destroy(q);
    return 0;
}
