/* The guest test program's subcommands (tests/vm/t_*.c). Each returns the exit
** status; checks are reported through vmlink.h. */
#ifndef PLVM_H
#define PLVM_H

int plvm_fbdev_screen(int argc, char **argv);
int plvm_fbdev_vfb(int argc, char **argv);
int plvm_v4l2(int argc, char **argv);
int plvm_gud_kernel(int argc, char **argv);
int plvm_gpio(int argc, char **argv);
int plvm_spi(int argc, char **argv);
int plvm_fbdemo(int argc, char **argv);
int plvm_plrender_fbdev(int argc, char **argv);
int plvm_plrender_gud(int argc, char **argv);
int plvm_plrender_spi(int argc, char **argv);

#endif
