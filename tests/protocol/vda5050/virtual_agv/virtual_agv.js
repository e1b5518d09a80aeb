// One independent VDA 5050 2.0.0 vehicle for Loadmaster's tests: vda-5050-lib's AgvController
// driving its VirtualAgvAdapter. Usage: node virtual_agv.js '<options as JSON>' with
// {brokerUrl, interfaceName, manufacturer, serialNumber, mapId, x, y, theta, lastNodeId,
//  timeLapse, tickRate, vehicleSpeed}. Prints "READY" once it listens for orders; SIGTERM
// stops it cleanly, so its connection goes OFFLINE (SIGKILL leaves the broker to publish its
// last will instead).
"use strict";

const { AgvController, VirtualAgvAdapter } = require("vda-5050-lib");

async function main() {
    const options = JSON.parse(process.argv[2] || "{}");
    const agvId = { manufacturer: options.manufacturer, serialNumber: options.serialNumber };
    const clientOptions = {
        interfaceName: options.interfaceName || "uagv",
        transport: { brokerUrl: options.brokerUrl },
        vdaVersion: "2.0.0",
    };
    const controllerOptions = {
        agvAdapterType: VirtualAgvAdapter,
        publishVisualizationInterval: 0,
    };
    const adapterOptions = {
        initialPosition: {
            mapId: options.mapId,
            x: options.x,
            y: options.y,
            theta: options.theta || 0,
            lastNodeId: options.lastNodeId,
        },
        timeLapse: options.timeLapse || 1,
        tickRate: options.tickRate || 5,
        vehicleSpeed: options.vehicleSpeed || 2,
    };
    const controller = new AgvController(agvId, clientOptions, controllerOptions, adapterOptions);
    // start() resolves before the controller subscribes to its order and instantActions
    // topics (that happens once the adapter is attached), and an order published in between
    // is lost: say READY only once it listens. _subscribeOnStarted is internal to 1.4.0,
    // the version package-lock.json keeps.
    const listening = new Promise(resolve => {
        const subscribe = controller._subscribeOnStarted.bind(controller);
        controller._subscribeOnStarted = async () => {
            await subscribe();
            resolve();
        };
    });
    await controller.start();
    await listening;
    process.stdout.write("READY\n");
    const stop = async () => {
        await controller.stop();
        process.exit(0);
    };
    process.on("SIGTERM", stop);
    process.on("SIGINT", stop);
}

main().catch(error => {
    process.stderr.write(`virtual AGV failed: ${error && error.stack ? error.stack : error}\n`);
    process.exit(1);
});
