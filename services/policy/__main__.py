from services.policy.service import main

main()
