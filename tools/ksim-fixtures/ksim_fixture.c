/* Answers fixture inputs with the Khepera Simulator 2.0's own code.
 *
 * Linked against KSim's unmodified robot.c (which the user fetches; see README.md). Reads a
 * bitmap of 500 lines of 500 '0'/'1' (line = y pixel) into KSim's world image, then input
 * lines from stdin, and prints one fixture line per input line:
 *
 *   ksim_fixture BITMAP sensors   "x y alpha"             ->  "x y alpha r0 .. r7"
 *   ksim_fixture BITMAP steps     "x y alpha left right"  ->  "x y alpha left right x1 y1 alpha1"
 *
 * sensors: KSim's InitSensors (IRSensorDistanceValue for each of the 8 sensors).
 * steps:   KSim's step without its controller, as RobotRunFast does it: save the pose, set
 *          the motors, SolveEffectors, TestCollision against the saved pose.
 *
 * Noise is made neutral: robot.c draws every noise term as Rnd(n), and rand() here always
 * returns 0x4000, half of RAND range, so Rnd(n) = n / 2 and every factor is exactly 1
 * (0.9 + 100 / 1000.0, 0.95 + 50 / 1000.0, 0.90 + 1000 / 10000.0). A raw IR sum of 0 then
 * reads Rnd(7) = 3; a raw sum is either 0 or at least 40, so 3 is printed as 0.
 * main() checks these identities before it reads anything.
 */
#include "header.h"
#include "robot.h"
#include "graphics.h"
#include "sim.h"
#include "world.h"

void InitSensors(struct Context *context);
void SolveEffectors(struct Context *context);
boolean TestCollision(struct Context *context, double ox, double oy, double oalpha);
struct Robot *CreateRobot(void);

/* KSim's motor indices (include.h): motor 0 drives the right wheel, motor 1 the left. */
enum { MOTOR_RIGHT = 0, MOTOR_LEFT = 1 };
enum { PIXELS = 500 };

int rand(void) { return 0x4000; }

/* KSim's sim.c defines Rnd as below; robot.c calls it for every noise term. */
long int Rnd(int x) { return ((long)(rand() & 0x7fff) * (long)x) / (long)0x8000; }

/* robot.c also calls into KSim's display, serial link and user program: none is used. */
void DrawRobotIRSensors(struct Robot *r) { (void)r; }
void DrawRobotEffectors(struct Robot *r) { (void)r; }
void DrawLittleRobot(struct Robot *a, struct Robot *b) { (void)a; (void)b; }
void DisplayComment(struct Context *c, char *t) { (void)c; (void)t; }
boolean khep_talk(int fd, char *s, char *r, int n) { (void)fd; (void)s; (void)r; (void)n; return FALSE; }
int serial_open(char *p) { (void)p; return -1; }
void SaveRobot(struct Robot *r, FILE *f) { (void)r; (void)f; }
void LoadRobot(struct Robot *r, FILE *f) { (void)r; (void)f; }
void ResetRobot(struct Robot *r) { (void)r; }
void FastStepRobot(struct Robot *r) { (void)r; }
boolean StepRobot(struct Robot *r) { (void)r; return TRUE; }

static int fail(const char *what) { fprintf(stderr, "ksim_fixture: %s\n", what); return 2; }

static int load_bitmap(const char *path, struct World *world)
{
  static char row[PIXELS + 16];
  FILE *f = fopen(path, "r");
  int i, j;
  if (!f) return 0;
  for (j = 0; j < PIXELS; j++)
  {
    if (!fgets(row, sizeof row, f) || strlen(row) < PIXELS) { fclose(f); return 0; }
    for (i = 0; i < PIXELS; i++)
      if (row[i] == '1') world->Image[i / 32][j] |= (u_long)1 << (i % 32);
  }
  fclose(f);
  return 1;
}

int main(int argc, char **argv)
{
  static char line[1024];
  struct Context context;
  struct Object no_lamps;
  struct Robot *robot;
  double x, y, alpha;
  int left, right, k, sensors;

  if (argc != 3 || (strcmp(argv[2], "sensors") && strcmp(argv[2], "steps")))
    return fail("usage: ksim_fixture BITMAP sensors|steps < input");
  if (!(0.9 + (double)Rnd(200) / 1000.0 == 1.0 && 0.95 + (double)Rnd(100) / 1000.0 == 1.0 &&
        0.90 + (double)Rnd(2000) / 10000.0 == 1.0 && Rnd(7) == 3))
    return fail("the noise stub is not neutral");
  sensors = !strcmp(argv[2], "sensors");

  memset(&context, 0, sizeof context);
  context.World = calloc(1, sizeof(struct World));
  if (!context.World || !load_bitmap(argv[1], context.World)) return fail("cannot read the bitmap");
  /* InitSensors also computes light values, walking the world's lamps: there are none. */
  memset(&no_lamps, 0, sizeof no_lamps);
  no_lamps.Type = BRICK;
  context.World->Objects = &no_lamps;
  context.Robot = robot = CreateRobot();
  robot->State |= DISTANCE_SENSOR_FLAG | MOTOR_VALUES_FLAG;

  while (fgets(line, sizeof line, stdin))
  {
    if (sensors ? sscanf(line, "%lf %lf %lf", &x, &y, &alpha) != 3
                : sscanf(line, "%lf %lf %lf %d %d", &x, &y, &alpha, &left, &right) != 5)
      return fail("a malformed input line");
    robot->X = x;
    robot->Y = y;
    robot->Alpha = alpha;
    if (sensors)
    {
      InitSensors(&context);
      printf("%.17g %.17g %.17g", x, y, alpha);
      for (k = 0; k < 8; k++)
      {
        int v = robot->IRSensor[k].DistanceValue;
        printf(" %d", v == 3 ? 0 : v);
      }
      printf("\n");
    }
    else
    {
      robot->Motor[MOTOR_LEFT].Value = (short)left;
      robot->Motor[MOTOR_RIGHT].Value = (short)right;
      SolveEffectors(&context);
      TestCollision(&context, x, y, alpha);
      printf("%.17g %.17g %.17g %d %d %.17g %.17g %.17g\n", x, y, alpha, left, right,
             robot->X, robot->Y, robot->Alpha);
    }
  }
  return 0;
}
