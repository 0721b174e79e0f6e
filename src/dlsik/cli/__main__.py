from dlsik.cli import main

main()
