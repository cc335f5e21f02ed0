// The subcommands of build/platoonlab; each returns the process exit code.
#ifndef PLATOONLAB_CLI_COMMANDS_H_
#define PLATOONLAB_CLI_COMMANDS_H_

namespace platoonlab::cli {

int RunCommand(int argc, char** argv);     // platoonlab run ...
int TraceCommand(int argc, char** argv);   // platoonlab trace ...
int ParamsCommand(int argc, char** argv);  // platoonlab params
int ServeCommand(int argc, char** argv);   // platoonlab serve ...
int WorkerCommand(int argc, char** argv);  // platoonlab worker ...
int TokenCommand(int argc,
                 char** argv);  // platoonlab token create|list|revoke ...

}  // namespace platoonlab::cli

#endif  // PLATOONLAB_CLI_COMMANDS_H_
