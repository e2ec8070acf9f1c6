from platform.cli import main

main()
